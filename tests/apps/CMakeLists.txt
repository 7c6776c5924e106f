# The command line: the parser in-process, and the built `attslam` binary end to end (exit codes, messages).
attslam_add_test(test_apps_cli SOURCES cli_test.cc LIBS attslam_apps)
target_compile_definitions(test_apps_cli PRIVATE ATTSLAM_BINARY="$<TARGET_FILE:attslam>")
add_dependencies(test_apps_cli attslam)
attslam_add_test(test_apps_model_cli SOURCES model_cli_test.cc LIBS attslam_apps LABEL unit)
attslam_add_test(test_apps_saliency_cli SOURCES saliency_cli_test.cc LIBS attslam_apps LABEL unit)
attslam_add_test(test_apps_child_process SOURCES child_process_test.cc LIBS attslam_apps LABEL unit)
attslam_add_test(test_apps_compare_plan SOURCES compare_plan_test.cc LIBS attslam_apps LABEL unit)
# `attslam compare` spawns /proc/self/exe, so it is tested through the binary.
attslam_add_test(test_apps_compare_cli SOURCES compare_cli_test.cc
  LIBS attslam_apps nlohmann_json::nlohmann_json LABEL integration)
target_compile_definitions(test_apps_compare_cli PRIVATE ATTSLAM_BINARY="$<TARGET_FILE:attslam>")
add_dependencies(test_apps_compare_cli attslam)
