// InterruptFlag: one stage's request that another stop a long step early, owned by the pipeline that joins them.
//
// Tracking raises it when it wants to insert a keyframe while mapping is busy (ORB-SLAM's InterruptBA); mapping
// clears it before a local BA and reads it between the BA's two stages. Neither stage holds a pointer to the
// other: both are handed this flag by the pipeline (slam/system.cc), which outlives them. Relaxed ordering is
// enough: the flag orders no other data, and a request seen one check late only costs one more BA stage.
#pragma once

#include <atomic>

namespace attslam::pipeline {

class InterruptFlag {
 public:
  void Raise() { raised_.store(true, std::memory_order_relaxed); }
  void Clear() { raised_.store(false, std::memory_order_relaxed); }
  bool raised() const { return raised_.load(std::memory_order_relaxed); }
  // The flag itself, for a reader below the pipeline layer: kernels::ba::RunLocalBundleAdjustment takes a
  // const std::atomic<bool>* (kernels/ does not include runtime/) and loads it with relaxed ordering too.
  const std::atomic<bool>* atomic() const { return &raised_; }

 private:
  std::atomic<bool> raised_{false};
};

}  // namespace attslam::pipeline
