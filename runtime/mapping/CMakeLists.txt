# runtime/mapping: local mapping, the map's only writer.
target_sources(attslam_runtime PRIVATE local_mapper.cc point_refresh.cc keyframe_insertion.cc recent_points.cc
  triangulation.cc fusion.cc local_ba.cc keyframe_culling.cc)
