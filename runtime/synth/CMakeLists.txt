target_sources(attslam_runtime PRIVATE
  texture.cc
  scene.cc
  renderer.cc
  default_trajectory.cc
  synthesize.cc
  realism.cc
)
