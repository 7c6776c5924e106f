add_executable(synth_benchmark synth_benchmark.cc)
target_link_libraries(synth_benchmark PRIVATE attslam::runtime benchmark::benchmark attslam_warnings)
add_executable(synth_realism synth_realism.cc)
target_link_libraries(synth_realism PRIVATE attslam::runtime CLI11::CLI11 attslam_warnings)
