# runtime/geometry: two-view initialisation (H / F model selection, as ORB-SLAM2's Initializer) and multi-view helpers.
attslam_add_layer(geometry
  SOURCES triangulation.cc two_view.cc two_view_reconstruction.cc
  LAYERS core
  PRIVATE_LIBS TBB::tbb)
