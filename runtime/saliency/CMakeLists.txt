target_sources(attslam_runtime PRIVATE
  saliency_source.cc
)
