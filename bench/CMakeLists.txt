# Google Benchmark programs, one per kernel family (*_benchmark.cc). Each times only the call, runs the reference
# in the same process and reports the ratio. Results per machine are committed under bench/baselines/.
function(attslam_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE attslam::kernels benchmark::benchmark attslam_warnings)
endfunction()

attslam_add_benchmark(hamming_benchmark hamming_benchmark.cc)

# Per-kernel benchmark folders.
foreach(dir orb ba cnn synth slam e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
