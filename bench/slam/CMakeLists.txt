# Full-length SLAM runs on synthetic EuRoC-trajectory sequences: the figures of the SLAM issue's table.
add_executable(slam_sequences slam_sequences.cc)
target_link_libraries(slam_sequences PRIVATE attslam::runtime nlohmann_json::nlohmann_json CLI11::CLI11 attslam_warnings)
