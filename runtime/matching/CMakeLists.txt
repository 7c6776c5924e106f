# runtime/matching: ORB descriptor matching with geometric gates (ORB-SLAM's ORBmatcher).
attslam_add_layer(matching
  SOURCES matcher.cc
  LAYERS frontend)
