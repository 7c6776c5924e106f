# runtime/mapping: local mapping, the map's only writer; LocalMapper composes the parts in the order of ORB-SLAM's
# LocalMapping (insertion, recent-point culling, triangulation, fusion, local BA, keyframe culling);
# final_poses.cc settles culled keyframes against the final map for the trajectory output.
attslam_add_layer(mapping
  SOURCES
    local_mapper.cc
    point_refresh.cc
    keyframe_insertion.cc
    recent_points.cc
    triangulation.cc
    fusion.cc
    local_ba.cc
    keyframe_culling.cc
    final_poses.cc
  LAYERS core frontend geometry map matching pipeline)
