# tests for runtime/core
attslam_add_test(test_core_lie SOURCES lie_test.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_core_camera SOURCES camera_test.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_core_options SOURCES options_test.cc calibration_test.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_core_trace SOURCES trace_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json LABELS "unit")
