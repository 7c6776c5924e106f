# attslam: embedded runtime for Attention-SLAM.
#
# Targets
#   attslam::kernels  hot compute (ORB, int8 CNN, BA); depends on nothing in runtime/ and not on OpenCV
#   attslam::runtime  the SLAM system: core types, dataset I/O, evaluation, stages
#   attslam           the command line (runtime/apps)
#
# A cross build for ARM boards (toolchains/aarch64-linux-gnu.cmake) sets ATTSLAM_KERNELS_ONLY=ON: it builds
# kernels/ and their tests only, and CTest runs them under qemu-aarch64 through CMAKE_CROSSCOMPILING_EMULATOR.
cmake_minimum_required(VERSION 3.25)
project(attslam VERSION 0.1.0 DESCRIPTION "Embedded runtime for Attention-SLAM" LANGUAGES CXX)

option(ATTSLAM_KERNELS_ONLY "Build only kernels/ and their tests (used by cross builds)" OFF)
option(ATTSLAM_BUILD_TESTS "Build the tests" ON)
option(ATTSLAM_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(ATTSLAM_BUILD_FUZZERS "Build the libFuzzer harnesses in tests/fuzz (clang only; preset 'fuzz')" OFF)
option(ATTSLAM_GTEST_FROM_SOURCE "Build GoogleTest from /usr/src/googletest (cross builds)" OFF)
set(ATTSLAM_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real test data (EuRoC frames, trajectories, BAL, ...); tests that need it skip when it is absent")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)  # build/release/bin/attslam, benchmarks beside it

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(AttslamCompilerFlags)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)  # header-only; kernels/cnn reads safetensors headers with it
if(NOT ATTSLAM_KERNELS_ONLY)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d saliency)
  find_package(TBB REQUIRED)
  find_package(CHOLMOD REQUIRED)  # kernels/ba: on the host the BA kernel is part of the product
  find_package(yaml-cpp REQUIRED)  # runtime/io: EuRoC sensor.yaml
  find_package(CLI11 CONFIG REQUIRED)  # runtime/apps and bench/: command-line options
endif()

add_subdirectory(kernels)
if(NOT ATTSLAM_KERNELS_ONLY)
  add_subdirectory(runtime)
endif()

# libFuzzer harnesses of the file readers (tests/fuzz, run by bench/fuzz/run.sh). libFuzzer ships with clang only;
# the preset `fuzz` compiles the libraries with -fsanitize=fuzzer-no-link,address,undefined for coverage feedback.
if(ATTSLAM_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ATTSLAM_BUILD_FUZZERS=ON needs clang (libFuzzer, -fsanitize=fuzzer), but the C++ compiler is "
                        "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}: configure with `cmake --preset fuzz` or "
                        "-DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(ATTSLAM_KERNELS_ONLY)
    message(FATAL_ERROR "ATTSLAM_BUILD_FUZZERS=ON needs runtime/io (the readers it fuzzes); ATTSLAM_KERNELS_ONLY is ON")
  endif()
  add_subdirectory(tests/fuzz)
endif()

if(ATTSLAM_BUILD_TESTS)
  enable_testing()
  include(AttslamTesting)
  add_subdirectory(tests)
endif()
if(ATTSLAM_BUILD_BENCH AND NOT ATTSLAM_KERNELS_ONLY)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()

include(AttslamInstall)
