# Kernel tests also run under qemu-aarch64 in the cross build: `ctest -L kernels`.
set_property(DIRECTORY PROPERTY LABELS kernels)
attslam_add_test(test_kernels_common SOURCES isa_test.cc status_test.cc LIBS attslam::kernels)
attslam_add_test(test_kernels_orb_hamming SOURCES hamming_test.cc LIBS attslam::kernels)

foreach(dir orb ba cnn)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
