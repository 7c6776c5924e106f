# runtime/mapping: local mapping, the map's only writer.
target_sources(attslam_runtime PRIVATE local_mapper.cc)
