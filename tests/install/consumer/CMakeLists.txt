# A project outside the tree that uses the installed attslam package: the whole runtime, and one layer alone.
cmake_minimum_required(VERSION 3.25)
project(attslam_consumer LANGUAGES CXX)
find_package(attslam REQUIRED)
add_executable(consumer_runtime consumer_runtime.cc)
target_link_libraries(consumer_runtime PRIVATE attslam::runtime)
add_executable(consumer_core consumer_core.cc)
target_link_libraries(consumer_core PRIVATE attslam::core)
