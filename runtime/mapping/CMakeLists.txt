# runtime/mapping: local mapping, the map's only writer; LocalMapper composes the parts in the order of ORB-SLAM's
# LocalMapping (insertion, recent-point culling, triangulation, fusion, local BA, keyframe culling).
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
  LAYERS core frontend geometry map matching pipeline)
