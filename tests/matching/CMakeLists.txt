# Matching tests: every search on hand-built FrameFeatures with known true correspondences.
attslam_add_test(test_matching_matcher SOURCES matcher_test.cc matcher_triangulation_test.cc LIBS attslam::runtime
  LABEL unit)
