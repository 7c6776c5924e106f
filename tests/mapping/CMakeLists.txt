# Mapping tests: each part of local mapping driven directly on hand-built maps and scenes with hand-computed
# expectations, and the LocalMapper composition on a small synthetic scene.
attslam_add_test(test_mapping_parts
  SOURCES point_refresh_test.cc keyframe_insertion_test.cc recent_points_test.cc keyframe_culling_test.cc
  LIBS attslam::runtime LABEL unit)
