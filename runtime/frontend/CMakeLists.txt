# runtime/frontend: image in, features out (OpenCV adapters around kernels/orb).
target_sources(attslam_runtime PRIVATE
  orb_adapter.cc
  orb_profile.cc
)
