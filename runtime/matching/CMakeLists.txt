# runtime/matching: ORB descriptor matching with geometric gates (ORB-SLAM's ORBmatcher).
target_sources(attslam_runtime PRIVATE
  matcher.cc
)
