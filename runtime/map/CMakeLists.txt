# runtime/map: keyframes, map points and the covisibility graph (written by mapping only), the immutable local map
# snapshot tracking reads, and the messages between the stages.
attslam_add_layer(map
  SOURCES map_types.cc local_map_snapshot.cc
  LAYERS core frontend)
