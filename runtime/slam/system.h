// The SLAM system: tracking and local mapping as two stages joined by messages only (pipeline/stage_port.h):
// MappingMessages down, a MappingReply after each one handled and LocalMapSnapshots back. One of two pipelines:
//
//   synchronous (threads = 1)  pipeline::SynchronousLink: mapping runs inside the tracking call that produced the
//                              message. Deterministic: the same input gives the same output, bit for bit. What
//                              tests use, and the single-core figure.
//   threaded (threads = 2)     pipeline::ThreadedLink: tracking on the caller's thread, mapping on its own (pinned
//                              to SystemOptions::mapping_core when set) behind a bounded message queue, a reply queue
//                              and a snapshot mailbox. Tracking never waits for mapping except for the snapshot of a
//                              freshly initialised map, and not even then with init_on_second_core (the two-view
//                              attempts on a worker thread, tracking/init_worker.h); a keyframe wanted while
//                              mapping is busy is not inserted
//                              (ORB-SLAM's monocular rule) and local BA is asked to stop early through the link's
//                              InterruptFlag.
// The System owns the pipeline, the pipeline owns mapping, and tracking holds only its port.
//
// Saliency (Attention-SLAM), when a source is set:
//   synchronous  the frame's own map is computed before tracking it, on the caller's thread (part of the frame's
//                tracking time): every weight, pose-only and keyframe, comes from the frame's own map (age 0).
//   threaded     the saliency stage (saliency_stage.h) runs on a third, background-class thread beside mapping:
//                tracking posts every frame and weights its pose-only optimisation from the newest map the stage
//                has published (frames.csv: saliency_age); keyframe messages pass through the stage, which
//                weights each keyframe from its own frame's map before mapping's BA sees it.
//
// Where the next stage attaches: loop closing takes keyframes from mapping through a second queue and, once a
// loop is corrected, publishes through the same snapshot mailbox.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "runtime/core/camera.h"
#include "runtime/core/trace.h"
#include "runtime/mapping/local_mapper.h"
#include "runtime/saliency/source_spec.h"
#include "runtime/slam/saliency_stage.h"
#include "runtime/tracking/tracker.h"

namespace attslam::slam {

struct SystemOptions {
  tracking::TrackerOptions tracking;
  mapping::LocalMapperOptions mapping;
  int threads = 1;          // 1: synchronous, 2: tracking and mapping threads
  // Threaded: the cores of the mapping and saliency stage threads (tracking runs on the caller's thread, which
  // the caller pins: RunOptions::pin). Unset: where the OS puts them.
  std::optional<int> mapping_core;
  std::optional<int> saliency_core;
  // Threaded: two-view initialisation on the init worker (on mapping's core when pinned) instead of the tracking
  // thread, where its attempts cost 5 to 20 ms a frame while the camera moves before a map exists. Off by
  // default for runs as fast as tracking goes: the worker then attempts only every second or third frame, which
  // on the built-in hand-held start sometimes meets a marginal (~1.0 deg) solve that tracking loses, and resets
  // (2 and 3 of 24 loaded runs; inline 0 of 24). RunOptions turns it on for --realtime, where it attempts every
  // frame.
  bool init_on_second_core = false;
  int queue_capacity = 8;   // keyframe messages in flight
  int saliency_queue_capacity = 64;  // threaded saliency: frame requests, holds and messages in flight
  // Attention-SLAM: the saliency source whose maps weight every keypoint (none: the ORB-SLAM baseline) and the
  // folder of the SalNavNet model files; the floor b of w = (p + b) / 255 is tracking.weights.floor.
  saliency::SaliencySpec saliency;
  std::filesystem::path model_dir;
  Status Validate() const;
};

class System {
 public:
  // With `trace` (core/trace.h; it must outlive the System): one track per thread ("tracking", and with two
  // threads "mapping" and, with a saliency source, "saliency"), made here before the threads start. Write it after
  // Finish().
  static Result<std::unique_ptr<System>> Create(const SystemOptions& options, const Camera& camera,
                                                trace::Recorder* trace = nullptr);
  ~System();

  Result<tracking::FrameResult> ProcessFrame(const cv::Mat& image, std::int64_t index, TimestampNs stamp);
  // End of stream: lets mapping finish the queued keyframes and stops its thread. Idempotent.
  void Finish();

  // After Finish():
  std::vector<mapping::KeyFrameRecord> KeyFrames() const;
  // The init worker's attempts with their frames (threaded mode), for frames.csv; empty without the worker.
  const std::vector<tracking::Tracker::FrameInitAttempt>& worker_init_attempts() const {
    return tracker_->worker_init_attempts();
  }
  // The saliency stage's counts and times (threaded mode with a saliency source), else null.
  const SaliencyStageStats* saliency_stage_stats() const;
  // A few keyframes with their own frame's saliency map, spread over the run (saliency/keyframe_samples.h);
  // empty without a saliency source.
  std::vector<saliency::KeyframeSaliencySample> SaliencySamples() const;
  // The saliency stage's error (threaded mode), if a map failed after the last frame ProcessFrame reported.
  std::optional<Status> saliency_failure() const;
  // CPU time of the mapping thread (threaded mode), else 0.
  double mapping_cpu_s() const;
  const mapping::MappingStats& mapping_stats() const;
  int map_points() const;
  int resets() const;

 private:
  struct SyncPipeline;
  struct ThreadedPipeline;
  System() = default;
  const mapping::LocalMapper& mapper() const;
  // ProcessFrame without its trace slice: saliency (or its hand-off) and tracking.
  Result<tracking::FrameResult> ProcessFrameStages(const cv::Mat& image, std::int64_t index, TimestampNs stamp);
  Result<tracking::FrameResult> ProcessWithSaliencyStage(const cv::Mat& image, std::int64_t index, TimestampNs stamp);

  // Exactly one of the two, for the life of the System; each holds its link and the LocalMapper behind it.
  std::unique_ptr<SyncPipeline> sync_;
  std::unique_ptr<ThreadedPipeline> threaded_;
  std::unique_ptr<tracking::Tracker> tracker_;  // after the pipelines: destroyed first
  // Synchronous mode: the saliency source runs on every frame before tracking, and saliency_map_ is that frame's
  // map. (Threaded mode: the source belongs to the pipeline's saliency stage.)
  std::unique_ptr<saliency::SaliencySource> saliency_;
  cv::Mat saliency_map_;
  saliency::KeyframeSaliencySamples saliency_samples_;  // synchronous mode: the keyframes' maps
  trace::Track* trace_ = nullptr;  // the tracking thread's track, null without a trace
  bool finished_ = false;
};

}  // namespace attslam::slam
