# Cross build for 64-bit ARM boards (Raspberry Pi 3/4, Jetson Nano class: Cortex-A53/A72), Debian's
# crossbuild-essential-arm64. NEON is baseline on aarch64; kernels with dotprod paths compile those files with
# their own flags and pick them at run time from HWCAP, so this baseline binary still uses sdot where it exists.
#
#   cmake --preset aarch64 && cmake --build --preset aarch64 && ctest --preset aarch64
#
# Tests run under qemu-aarch64 (Debian's qemu-user) through CMAKE_CROSSCOMPILING_EMULATOR; the sysroot of the
# cross toolchain provides the arm64 loader and libstdc++.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(ATTSLAM_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${ATTSLAM_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${ATTSLAM_CROSS_TRIPLE}-g++)

if(NOT DEFINED ATTSLAM_AARCH64_FLAGS)
  set(ATTSLAM_AARCH64_FLAGS "-march=armv8-a -mtune=cortex-a72")
endif()
set(CMAKE_C_FLAGS_INIT "${ATTSLAM_AARCH64_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${ATTSLAM_AARCH64_FLAGS}")

set(CMAKE_FIND_ROOT_PATH /usr/${ATTSLAM_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)   # Eigen is header-only and architecture-independent
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

find_program(ATTSLAM_QEMU_AARCH64 qemu-aarch64)
if(ATTSLAM_QEMU_AARCH64)
  # -cpu max exposes every optional extension (dotprod, i8mm, ...) so all dispatched paths are exercised.
  set(CMAKE_CROSSCOMPILING_EMULATOR ${ATTSLAM_QEMU_AARCH64} -cpu max -L /usr/${ATTSLAM_CROSS_TRIPLE})
endif()

# Only kernels/ cross-builds: it needs nothing but Eigen headers and GoogleTest sources.
set(ATTSLAM_KERNELS_ONLY ON CACHE BOOL "" FORCE)
set(ATTSLAM_GTEST_FROM_SOURCE ON CACHE BOOL "" FORCE)
set(ATTSLAM_BUILD_BENCH OFF CACHE BOOL "" FORCE)
