# runtime/synth: the renderer of EuRoC-format synthetic sequences with exact ground truth.
attslam_add_layer(synth
  SOURCES texture.cc scene.cc renderer.cc default_trajectory.cc synthesize.cc realism.cc
  LAYERS core io
  PRIVATE_LIBS TBB::tbb)
