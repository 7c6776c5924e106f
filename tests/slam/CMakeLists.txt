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
attslam_add_test(test_slam_replay_pacer SOURCES replay_pacer_test.cc LIBS attslam::runtime LABEL unit)

# Result digests of `attslam run --threads 1` (run_digest.cmake): a refactor keeps them; a change of behaviour
# updates them in a commit of its own that gives the reason. Values: trajectory.txt;keyframes.txt;stats.json.
# History: stats.json digests changed when stats.json gained "saliency": {source, floor} (trajectories and
# keyframes identical to the pre-refactor commit 9f634e0), and again when it gained frames_skipped, skipped and loops
# (--skip-bad-frames, --loop; trajectories and keyframes unchanged). Trajectories and keyframes changed with the
# stand-still keyframe rule, the ratio test of the triangulation search and its 3 % baseline (issue 15: the scale
# jumps on repeated textures); with those three set to ORB-SLAM's values the old trajectory and keyframe digests
# came out again, so nothing else moved. stats.json then also gained ate.window_scale, ate_per_map, ate_all_maps,
# initializations and keyframes_refused_standing_still. The built-in default changed once more when it became the
# realistic flight (attslam synth --realistic: a hall, repeated textures, exposure steps, blur, noise, a hand-held
# start): a different sequence. Then (issue 15, session 10) the built-in default's trajectory and stats.json changed
# with the trajectory output (frames follow the newest keyframe, culled keyframes solved again against the final
# map) while its keyframes.txt stayed the same; the shared-renderer V1_01 changed with the initialisation's F-first
# zone too (now F at frame 110). Then stats.json alone changed when it gained "format": "attslam-run",
# "format_version" and saliency.keyframe_overlays (for `attslam report`); trajectories and keyframes unchanged.
set(digest_script ${CMAKE_CURRENT_SOURCE_DIR}/run_digest.cmake)
set(digest_common -DATTSLAM=$<TARGET_FILE:attslam> -DDATA_DEFAULT=${ATTSLAM_SHARED_DATA})
add_test(NAME slam.digest.builtin_default
  COMMAND ${CMAKE_COMMAND} ${digest_common} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/digest_default
    "-DEXPECTED=679d8cb8c18e28535fe7f77aafa2b5d903e5a53badeef0f0cd1133b28c94080d;599be3ad3c988aa04b0d60a451cddf91c3b407fdf9e0060645795af7ba865287;2a24436fc158471e53e5627630ace85ea6a6fdb8be942d96f8a79f89926fe20e"
    -P ${digest_script})
add_test(NAME slam.digest.euroc_v1_01_micro
  COMMAND ${CMAKE_COMMAND} ${digest_common} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/digest_micro
    -DDATA_SEQUENCE=euroc/V1_01_micro
    "-DEXPECTED=7b035cd8ab1be5dce3c4df90f6129bf2744cea13c35172e7dad1be36dba76c24;7b035cd8ab1be5dce3c4df90f6129bf2744cea13c35172e7dad1be36dba76c24;6ea7785c17e56021fd2e8682a95fc7400c627a5b4441c02c5acfd4227aa03b57"
    -P ${digest_script})
# 600 frames (30 s) of V1_01_easy from the shared renderer, seed 1, fountain textures; rendered once per build tree.
add_test(NAME slam.digest.shared_renderer_v1_01_600
  COMMAND ${CMAKE_COMMAND} ${digest_common} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/digest_v1_01_600
    -DRENDER_GT=euroc_gt/V1_01_easy.txt "-DRENDER_ARGS=--seed;1;--duration-s;30"
    "-DEXPECTED=1724d052547e4bf2d9827d450e3b001073fa6ba7fc4cecc53d998aca53e962fc;4da60a684eee2579d814f43c41a6e8cf19041303cea043c727b57096a7a9a12d;08414b0c438c67fe5480734b294555bf6af15d64a938fc6bae5c39dbf85f6d65"
    -P ${digest_script})
set_tests_properties(slam.digest.builtin_default slam.digest.euroc_v1_01_micro slam.digest.shared_renderer_v1_01_600
  PROPERTIES LABELS integration SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 1200)
attslam_add_test(test_slam_saliency_run SOURCES saliency_run_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
target_compile_definitions(test_slam_saliency_run PRIVATE ATTSLAM_IO_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/io/data")
attslam_add_test(test_slam_entropy_report SOURCES entropy_report_test.cc LIBS attslam::runtime LABEL unit)
attslam_add_test(test_slam_entropy_run SOURCES entropy_run_test.cc LIBS attslam::runtime nlohmann_json::nlohmann_json
                 LABEL integration)
