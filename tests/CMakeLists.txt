# Unit tests mirror runtime/ and kernels/; integration tests run whole jobs. Labels (one per test, attslam_add_test LABEL): unit, data (needs
# ../shared/data), kernels (also run under qemu in the aarch64 build), integration.
add_library(attslam_test_support STATIC support/test_data.cc)
target_include_directories(attslam_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(attslam_test_support PUBLIC GTest::gtest)

add_subdirectory(kernels)
if(NOT ATTSLAM_KERNELS_ONLY)
  add_subdirectory(core)
  add_subdirectory(pipeline)
  add_subdirectory(geometry)
  add_subdirectory(io)
  add_subdirectory(eval)
  add_subdirectory(synth)
  add_subdirectory(frontend)
  add_subdirectory(matching)
  add_subdirectory(slam)
  add_subdirectory(apps)
endif()
