# kernels/cnn tests: no OpenCV and no runtime/, so they cross-build and run the NEON paths under qemu.
attslam_add_test(test_kernels_cnn SOURCES cnn_f32_test.cc salnavnet_test.cc qu8_conv_test.cc salnavnet_q8_test.cc
  LIBS attslam::kernels LABEL unit)
attslam_add_test(test_kernels_cnn_model_file SOURCES model_file_test.cc LIBS attslam::kernels LABEL unit)
