# Whole-system SLAM runs on sequences rendered on the fly.
attslam_add_test(test_slam_integration SOURCES slam_integration_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
attslam_add_test(test_slam_run_cli SOURCES run_cli_test.cc LIBS nlohmann_json::nlohmann_json LABEL integration)
target_compile_definitions(test_slam_run_cli PRIVATE ATTSLAM_BINARY="$<TARGET_FILE:attslam>")
add_dependencies(test_slam_run_cli attslam)
attslam_add_test(test_slam_tracking_allocation SOURCES tracking_allocation_test.cc LIBS attslam::runtime LABEL integration)
attslam_add_test(test_slam_tracking_protocol SOURCES tracking_protocol_test.cc LIBS attslam::runtime LABEL integration)
