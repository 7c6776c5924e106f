# runtime/saliency: attention maps (SalNavNet f32/int8 on kernels/cnn, centre bias, spectral residual). Uses no
# other layer: how good a source is, is eval's question.
attslam_add_layer(saliency
  SOURCES center_bias.cc keyframe_samples.cc keypoint_weights.cc map_directory.cc saliency_source.cc source_spec.cc
  PUBLIC_LIBS ${OpenCV_LIBS})
target_include_directories(attslam_saliency SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
