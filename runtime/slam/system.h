// The SLAM system: tracking and local mapping as two stages joined by a bounded keyframe queue and a snapshot
// mailbox (pipeline/), in one of two modes:
//
//   synchronous (threads = 1)  mapping runs inside the tracking call that produced the keyframe. Deterministic:
//                              the same input gives the same output, bit for bit. What tests use, and the
//                              single-core figure.
//   threaded (threads = 2)     tracking on the caller's thread, mapping on its own (pinned to core 1 when
//                              pin_cores). Tracking never waits for mapping except for the snapshot of a freshly
//                              initialised map; a keyframe wanted while mapping is busy is not inserted (ORB-SLAM's
//                              monocular rule) and local BA is asked to stop early.
//
// Where the next stages attach: saliency fills KeyFrameData::weights between tracking and mapping (a stage on
// the keyframe queue); loop closing takes keyframes from mapping through a second queue and, once a loop is
// corrected, publishes through the same snapshot mailbox.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "runtime/core/camera.h"
#include "runtime/mapping/local_mapper.h"
#include "runtime/tracking/tracker.h"

namespace attslam::slam {

struct SystemOptions {
  tracking::TrackerOptions tracking;
  mapping::LocalMapperOptions mapping;
  int threads = 1;          // 1: synchronous, 2: tracking and mapping threads
  bool pin_cores = false;   // threaded: tracking stays where it is, mapping goes to core 1
  int queue_capacity = 8;   // keyframe messages in flight
  Status Validate() const;
};

class System {
 public:
  static Result<std::unique_ptr<System>> Create(const SystemOptions& options, const Camera& camera);
  ~System();

  Result<tracking::FrameResult> ProcessFrame(const cv::Mat& image, std::int64_t index, TimestampNs stamp);
  // End of stream: lets mapping finish the queued keyframes and stops its thread. Idempotent.
  void Finish();

  // After Finish():
  std::vector<mapping::KeyFrameRecord> KeyFrames() const;
  const mapping::MappingStats& mapping_stats() const;
  int map_points() const;
  int resets() const;

 private:
  class SyncLink;
  class ThreadedLink;
  System() = default;

  std::unique_ptr<tracking::MappingLink> link_;
  std::unique_ptr<tracking::Tracker> tracker_;
  bool finished_ = false;
  // Mapping lives inside the link (its thread owns it in threaded mode).
  mapping::LocalMapper* mapper_ = nullptr;
};

}  // namespace attslam::slam
