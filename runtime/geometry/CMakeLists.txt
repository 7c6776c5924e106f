# runtime/geometry: two-view initialisation (H / F model selection, as ORB-SLAM2's Initializer) and multi-view helpers.
target_sources(attslam_runtime PRIVATE
  triangulation.cc
  two_view.cc
)
