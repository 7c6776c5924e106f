# Map tests: storage, observations, erasing, merging, covisibility and point geometry on hand-built maps, and the
# local map snapshot tracking reads.
attslam_add_test(test_map_types SOURCES map_types_test.cc covisibility_test.cc LIBS attslam::runtime LABEL unit)
attslam_add_test(test_map_local_snapshot SOURCES local_map_snapshot_test.cc LIBS attslam::runtime LABEL unit)
