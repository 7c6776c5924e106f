# runtime/tracking: per-frame pose estimation against the published local map snapshot.
target_sources(attslam_runtime PRIVATE
  keyframe_decision.cc
  keyframe_insertion.cc
  local_map.cc
  mapping_client.cc
  pose_refinement.cc
  snapshot_matcher.cc
  tracked_frame.cc
  tracker.cc
  tracking_state.cc
  two_view_initializer.cc
)
