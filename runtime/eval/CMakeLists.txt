target_sources(attslam_runtime PRIVATE
  alignment.cc
  association.cc
  evaluate.cc
  metrics.cc
  stats.cc
)
