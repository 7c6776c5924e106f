# runtime/eval: trajectory metrics (ATE/RPE with Umeyama alignment), run statistics, and the scoring of saliency
# sources on fixation data (which is why eval sits above saliency, and saliency knows nothing of eval).
attslam_add_layer(eval
  SOURCES
    alignment.cc
    association.cc
    compare_report.cc
    compare_table.cc
    entropy.cc
    evaluate.cc
    metrics.cc
    saliency_eval.cc
    saliency_metrics.cc
    scale_drift.cc
    stats.cc
  LAYERS core saliency
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
