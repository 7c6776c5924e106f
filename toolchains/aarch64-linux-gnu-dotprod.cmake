# Variant for Cortex-A55/A76 class cores (Raspberry Pi 5, RK3588, Jetson Orin): ARMv8.2-A with the dot-product
# extension as baseline, so every file, not only the dispatched dotprod kernels, may use sdot/udot.
set(ATTSLAM_AARCH64_FLAGS "-march=armv8.2-a+dotprod -mtune=cortex-a76")
include(${CMAKE_CURRENT_LIST_DIR}/aarch64-linux-gnu.cmake)
