# kernels/ba tests; skipped with the kernel where TBB or CHOLMOD is missing (the aarch64 cross build).
get_property(attslam_have_ba GLOBAL PROPERTY ATTSLAM_HAVE_KERNELS_BA)
if(NOT attslam_have_ba)
  return()
endif()
attslam_add_test(test_kernels_ba
  SOURCES jacobian_test.cc schur_test.cc solver_test.cc covariance_test.cc pose_optimizer_test.cc bal_reader_test.cc
    linearize_kernel_test.cc local_ba_schedule_test.cc
  LIBS attslam::kernels LABEL unit)
attslam_add_test(test_kernels_ba_bal_data SOURCES bal_data_test.cc LIBS attslam::kernels LABEL data)
