# runtime/map: keyframes, map points and the covisibility graph (written by mapping only), and the immutable local
# map snapshot tracking reads.
target_sources(attslam_runtime PRIVATE
  map_types.cc
  local_map_snapshot.cc
)
