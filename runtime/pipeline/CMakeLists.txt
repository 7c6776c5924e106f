# runtime/pipeline: the lock-free plumbing between the tracking and mapping stages (SPSC message queues, the
# local-map snapshot mailbox, named and pinned stage threads). The queue and mailbox are header-only templates.
find_package(Threads REQUIRED)
target_link_libraries(attslam_runtime PUBLIC Threads::Threads)
target_sources(attslam_runtime PRIVATE
  stage_thread.cc
)
