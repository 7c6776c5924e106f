# runtime/tracking: per-frame pose estimation against the published local map snapshot.
attslam_add_layer(tracking
  SOURCES tracker.cc tracker_initialization.cc tracker_search.cc keyframe_decision.cc
  LAYERS core frontend geometry map matching)
