# ORB extraction on the real EuRoC frames: every ISA this CPU runs and cv::ORB (one thread) in the same process.
attslam_add_benchmark(orb_benchmark orb_benchmark.cc)
target_link_libraries(orb_benchmark PRIVATE attslam::runtime)
target_compile_definitions(orb_benchmark PRIVATE ATTSLAM_SHARED_DATA_DEFAULT="${ATTSLAM_SHARED_DATA}")
