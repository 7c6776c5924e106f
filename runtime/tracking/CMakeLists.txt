# runtime/tracking: per-frame pose estimation against the published local map snapshot.
target_sources(attslam_runtime PRIVATE tracker.cc tracker_initialization.cc tracker_search.cc keyframe_decision.cc)
