# runtime/pipeline: the lock-free plumbing between stages (SPSC message queues, the local-map snapshot mailbox, the
# interrupt flag, named and pinned stage threads). Generic: it knows no message or map type and uses no other layer.
attslam_add_layer(pipeline
  SOURCES stage_thread.cc
  PUBLIC_LIBS Threads::Threads)
