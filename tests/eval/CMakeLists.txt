# tests for runtime/eval
attslam_add_test(test_eval_entropy SOURCES test_entropy.cc LIBS attslam::eval LABELS "unit")
attslam_add_test(test_eval_compare_table SOURCES test_compare_table.cc LIBS attslam::eval LABELS "unit")
attslam_add_test(test_eval_compare_report SOURCES test_compare_report.cc
  LIBS attslam::eval nlohmann_json::nlohmann_json LABELS "unit")
attslam_add_test(test_eval_stats SOURCES test_stats.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_eval_association SOURCES test_association.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_eval_alignment SOURCES test_alignment.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_eval_ate SOURCES test_ate.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_eval_scale_drift SOURCES test_scale_drift.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_eval_rpe SOURCES test_rpe.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_eval_log_error SOURCES test_log_error.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_eval_evaluate SOURCES test_evaluate.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_eval_reference_data SOURCES test_reference_data.cc LIBS attslam::runtime LABELS "unit;data")

# `attslam eval` in-process (attslam_apps) and, for exit codes, the built binary.
if(TARGET attslam_apps)
  attslam_add_test(test_eval_cli SOURCES test_eval_cli.cc
    LIBS attslam_apps attslam::runtime nlohmann_json::nlohmann_json LABELS "unit")
  target_compile_definitions(test_eval_cli PRIVATE ATTSLAM_BINARY="$<TARGET_FILE:attslam>")
  add_dependencies(test_eval_cli attslam)
  attslam_add_test(test_eval_cli_data SOURCES test_eval_cli_data.cc
    LIBS attslam_apps attslam::runtime nlohmann_json::nlohmann_json LABELS "unit;data")
endif()
attslam_add_test(test_eval_saliency_metrics SOURCES test_saliency_metrics.cc LIBS attslam::runtime LABEL unit)
attslam_add_test(test_eval_saliency_metrics_data SOURCES test_saliency_metrics_data.cc LIBS attslam::runtime LABEL data)
