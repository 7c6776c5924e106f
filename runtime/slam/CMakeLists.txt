# runtime/slam: the system that joins the stages (synchronous or on two threads).
target_sources(attslam_runtime PRIVATE system.cc run.cc)
