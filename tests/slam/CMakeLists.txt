# Whole-system SLAM runs on sequences rendered on the fly.
attslam_add_test(test_slam_integration SOURCES slam_integration_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
attslam_add_test(test_slam_run_cli SOURCES run_cli_test.cc LIBS nlohmann_json::nlohmann_json LABEL integration)
target_compile_definitions(test_slam_run_cli PRIVATE ATTSLAM_BINARY="$<TARGET_FILE:attslam>")
add_dependencies(test_slam_run_cli attslam)
# Fault injection: broken frames, unwritable and full output folders, SIGTERM and kill -9 at random moments.
attslam_add_test(test_slam_run_faults SOURCES run_faults_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
target_compile_definitions(test_slam_run_faults PRIVATE ATTSLAM_BINARY="$<TARGET_FILE:attslam>"
                                                         ATTSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_slam_run_faults attslam)
attslam_add_test(test_slam_run_loop SOURCES run_loop_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
attslam_add_test(test_slam_tracking_allocation SOURCES tracking_allocation_test.cc LIBS attslam::runtime
                 LABEL integration STRESS)
attslam_add_test(test_slam_tracking_protocol SOURCES tracking_protocol_test.cc LIBS attslam::runtime
                 LABEL integration STRESS)
attslam_add_test(test_slam_saliency_stage SOURCES saliency_stage_test.cc LIBS attslam::runtime LABEL unit STRESS)

# Result digests of `attslam run --threads 1` (run_digest.cmake): a refactor keeps them; a change of behaviour
# updates them in a commit of its own that gives the reason. Values: trajectory.txt;keyframes.txt;stats.json.
# History: stats.json digests changed when stats.json gained "saliency": {source, floor} (trajectories and
# keyframes identical to the pre-refactor commit 9f634e0), and again when it gained frames_skipped, skipped and loops
# (--skip-bad-frames, --loop; trajectories and keyframes unchanged).
set(digest_script ${CMAKE_CURRENT_SOURCE_DIR}/run_digest.cmake)
set(digest_common -DATTSLAM=$<TARGET_FILE:attslam> -DDATA_DEFAULT=${ATTSLAM_SHARED_DATA})
add_test(NAME slam.digest.builtin_default
  COMMAND ${CMAKE_COMMAND} ${digest_common} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/digest_default
    "-DEXPECTED=7b807c12b0278b48013178e0352dd4f7a2fac5d1036ca20bd0475843c60045d1;18304dcc21dca48343ab11ad42ed86ee4028c7e422b6416ce8e8d7ab86d63a1f;069f5fe8f2cd4d2ffc45209024cc969261bd1ce4bda41ec617081ac4516913cf"
    -P ${digest_script})
add_test(NAME slam.digest.euroc_v1_01_micro
  COMMAND ${CMAKE_COMMAND} ${digest_common} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/digest_micro
    -DDATA_SEQUENCE=euroc/V1_01_micro
    "-DEXPECTED=7b035cd8ab1be5dce3c4df90f6129bf2744cea13c35172e7dad1be36dba76c24;7b035cd8ab1be5dce3c4df90f6129bf2744cea13c35172e7dad1be36dba76c24;29232d7f90bdc64750cbbe431d93d7d2ea03afaf4253ed6b80b796af425060f3"
    -P ${digest_script})
# 600 frames (30 s) of V1_01_easy from the shared renderer, seed 1, fountain textures; rendered once per build tree.
add_test(NAME slam.digest.shared_renderer_v1_01_600
  COMMAND ${CMAKE_COMMAND} ${digest_common} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/digest_v1_01_600
    -DRENDER_GT=euroc_gt/V1_01_easy.txt "-DRENDER_ARGS=--seed;1;--duration-s;30"
    "-DEXPECTED=75940177431710bb19a86f333b570b46e48be1cc459968543e6aa5c8719374ff;bf549b6af1037e679f3c043153959b7f77f336b891ecac949d0112b7218365a9;ff8852511b213f58370b9c128c06559282a88ca30c64d0051a97446737060a68"
    -P ${digest_script})
set_tests_properties(slam.digest.builtin_default slam.digest.euroc_v1_01_micro slam.digest.shared_renderer_v1_01_600
  PROPERTIES LABELS integration SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 1200)
attslam_add_test(test_slam_saliency_run SOURCES saliency_run_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
target_compile_definitions(test_slam_saliency_run PRIVATE ATTSLAM_IO_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/io/data")
attslam_add_test(test_slam_entropy_report SOURCES entropy_report_test.cc LIBS attslam::runtime LABEL unit)
attslam_add_test(test_slam_entropy_run SOURCES entropy_run_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
