# runtime/frontend: image in, features out (OpenCV adapters around kernels/orb).
target_sources(attslam_runtime PRIVATE
  frame_features.cc
  orb_adapter.cc
  orb_profile.cc
)
