# kernels/cnn tests: no OpenCV and no runtime/, so they cross-build and run the NEON paths under qemu.
attslam_add_test(test_kernels_cnn SOURCES cnn_f32_test.cc salnavnet_test.cc qu8_conv_test.cc qu8_ops_test.cc
  salnavnet_q8_test.cc
  LIBS attslam::kernels LABEL unit)
attslam_add_test(test_kernels_cnn_model_file SOURCES model_file_test.cc LIBS attslam::kernels LABEL unit)

# fp32 network against PyTorch: on the committed golden data, and (host builds) on data regenerated with this
# machine's python3-torch when it is installed (skipped otherwise, a failure under CI=true).
attslam_add_test(test_kernels_cnn_torch_golden SOURCES torch_golden_test.cc LIBS attslam::kernels LABEL unit)
target_compile_definitions(test_kernels_cnn_torch_golden PRIVATE
  ATTSLAM_CNN_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME cnn_torch_golden_live
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/torch_golden_live.sh /usr/bin/python3
            ${PROJECT_SOURCE_DIR}/quantized_models/tools/make_golden.py ${CMAKE_CURRENT_BINARY_DIR}/golden_live
            $<TARGET_FILE:test_kernels_cnn_torch_golden>)
  set_tests_properties(cnn_torch_golden_live PROPERTIES SKIP_RETURN_CODE 77 LABELS unit)
endif()
