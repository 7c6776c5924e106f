# runtime/core: types, camera models, Lie groups, options. Uses no other layer.
attslam_add_layer(core
  SOURCES calibration.cc camera.cc lie.cc options.cc trace.cc
  PUBLIC_LIBS Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
target_include_directories(attslam_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
