# Unit tests mirror runtime/ and kernels/; integration tests run whole jobs. Labels (one per test, attslam_add_test LABEL): unit, data (needs
# ../shared/data), kernels (also run under qemu in the aarch64 build), integration.
add_library(attslam_test_support STATIC support/test_data.cc)
target_include_directories(attslam_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(attslam_test_support PUBLIC GTest::gtest)
if(CMAKE_CXX_FLAGS MATCHES "sanitize=thread" AND NOT ATTSLAM_KERNELS_ONLY)
  # See support/tsan_environment.cc: TBB's and OpenCV's pools run on the calling thread under TSan.
  # An object library, so the environment's static registration is not dropped by the static-library linker.
  add_library(attslam_tsan_environment OBJECT support/tsan_environment.cc)
  target_link_libraries(attslam_tsan_environment PUBLIC GTest::gtest TBB::tbb ${OpenCV_LIBS})
  target_include_directories(attslam_tsan_environment SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(attslam_test_support PUBLIC attslam_tsan_environment $<TARGET_OBJECTS:attslam_tsan_environment>)
endif()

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
  add_subdirectory(map)
  add_subdirectory(tracking)
  add_subdirectory(slam)
  add_subdirectory(apps)
endif()
