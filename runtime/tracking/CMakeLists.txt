# runtime/tracking: per-frame pose estimation against the published local map snapshot. Tracker composes the parts:
# the state machine, the two-view initialiser, the motion model, the snapshot searches and the local map, pose
# refinement and keyframe insertion; it reaches mapping only through a pipeline port (mapping_client.h).
attslam_add_layer(tracking
  SOURCES
    entropy_criterion.cc
    init_worker.cc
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
  LAYERS core eval frontend geometry map matching pipeline saliency)
