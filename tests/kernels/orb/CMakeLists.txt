# ORB kernel tests: no OpenCV and no runtime/, so they cross-build and run under qemu (`ctest -L kernels` in the
# aarch64 build runs the NEON paths). Synthetic images for the unit tests; the real EuRoC frames (data label) are
# read with the test's own PNG reader.
attslam_add_test(test_kernels_orb SOURCES orb_kernels_test.cc orb_distribute_test.cc orb_extractor_test.cc
  LIBS attslam::kernels LABEL unit STRESS)
attslam_add_test(test_kernels_orb_real_frames SOURCES orb_real_frames_test.cc png_gray.cc
  LIBS attslam::kernels LABEL data)
