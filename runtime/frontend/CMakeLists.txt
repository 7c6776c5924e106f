# runtime/frontend: image in, features out (OpenCV adapters around kernels/orb).
attslam_add_layer(frontend
  SOURCES frame_features.cc orb_adapter.cc orb_profile.cc
  LAYERS core io)
