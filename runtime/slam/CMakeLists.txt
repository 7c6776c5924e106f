# runtime/slam: the system that joins the stages (synchronous or on two threads) and `run` over a sequence.
attslam_add_layer(slam
  SOURCES system.cc saliency_stage.cc run.cc entropy_report.cc replay_pacer.cc
  LAYERS core eval io map mapping pipeline saliency tracking
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
