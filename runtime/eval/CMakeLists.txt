target_sources(attslam_runtime PRIVATE
  alignment.cc
  association.cc
  evaluate.cc
  metrics.cc
  saliency_eval.cc
  saliency_metrics.cc
  stats.cc
)
