# Tracking tests: each part of the tracker driven directly with hand-built frames, snapshots and poses.
attslam_add_test(test_tracking_keyframe_decision SOURCES keyframe_decision_test.cc entropy_criterion_test.cc
                 LIBS attslam::runtime LABEL unit)
attslam_add_test(test_tracking_parts
  SOURCES motion_model_test.cc tracking_state_test.cc mapping_client_test.cc snapshot_matcher_test.cc
          local_map_test.cc pose_refinement_test.cc weighted_pose_test.cc keyframe_insertion_test.cc
  LIBS attslam::runtime LABEL unit)
# Two-view initialisation, inline and on the init worker's thread (also built and run under TSan by .ci/run).
attslam_add_test(test_tracking_initialisation SOURCES two_view_initializer_test.cc LIBS attslam::tracking LABEL unit)
