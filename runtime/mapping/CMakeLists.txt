# runtime/mapping: local mapping, the map's only writer.
attslam_add_layer(mapping
  SOURCES local_mapper.cc
  LAYERS core frontend geometry map matching pipeline)
