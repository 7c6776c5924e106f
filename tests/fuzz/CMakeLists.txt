# libFuzzer harnesses of every file reader (issue 19). Built only with ATTSLAM_BUILD_FUZZERS=ON (preset `fuzz`:
# clang, the libraries compiled with -fsanitize=fuzzer-no-link,address,undefined); bench/fuzz/run.sh runs them
# on the seed corpora in corpus/<name>/. `cmake --build --preset fuzz` builds the target attslam_fuzzers: the
# harnesses and the libraries they link, not the rest of the tree.
#
#   attslam_add_fuzzer(<name> LIBS <targets...>)  ->  bin/<name>_fuzzer from <name>_fuzzer.cc
add_custom_target(attslam_fuzzers)
function(attslam_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(target ${name}_fuzzer)
  add_executable(${target} ${target}.cc)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} attslam_warnings)
  # The harness provides LLVMFuzzerTestOneInput; -fsanitize=fuzzer links libFuzzer's main (the libraries were
  # compiled with fuzzer-no-link, which only instruments).
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(attslam_fuzzers ${target})
endfunction()

attslam_add_fuzzer(settings LIBS attslam::io)
attslam_add_fuzzer(euroc_sensor_yaml LIBS attslam::io)
attslam_add_fuzzer(trajectory LIBS attslam::io)
attslam_add_fuzzer(euroc_image_list LIBS attslam::io)
attslam_add_fuzzer(safetensors LIBS attslam::kernels)
attslam_add_fuzzer(model LIBS attslam::kernels)

# The generator of corpus/model/ (see its header comment); built on request only.
add_executable(make_model_seeds EXCLUDE_FROM_ALL make_model_seeds.cc)
target_link_libraries(make_model_seeds PRIVATE attslam::kernels attslam_warnings)
