target_sources(attslam_runtime PRIVATE
  calibration.cc
  camera.cc
  lie.cc
  options.cc
)
