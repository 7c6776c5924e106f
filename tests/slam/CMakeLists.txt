# Whole-system SLAM runs on sequences rendered on the fly.
attslam_add_test(test_slam_integration SOURCES slam_integration_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
