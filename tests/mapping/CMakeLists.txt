# Mapping tests: each part of local mapping driven directly on hand-built maps and scenes with hand-computed
# expectations (test_mapping_parts), and LocalMapper, their composition, on a small synthetic scene.
attslam_add_test(test_mapping_parts
  SOURCES point_refresh_test.cc keyframe_insertion_test.cc recent_points_test.cc triangulation_test.cc
    fusion_test.cc local_ba_test.cc keyframe_culling_test.cc final_poses_test.cc
  LIBS attslam::mapping LABEL unit)
attslam_add_test(test_mapping_local_mapper SOURCES local_mapper_test.cc LIBS attslam::mapping LABEL unit)
# The saliency weights through LocalMapper's initial and local BA against derived amounts (issue 14's acceptance).
attslam_add_test(test_mapping_weighted_ba SOURCES weighted_ba_test.cc LIBS attslam::mapping attslam::saliency
  LABEL unit)
