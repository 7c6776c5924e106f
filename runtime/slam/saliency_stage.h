// The saliency stage of the two-thread pipeline: Attention-SLAM's maps computed beside mapping, on the second core,
// so that the tracking thread never waits for the CNN.
//
//   tracking ──frames, holds, mapping messages──▶ saliency stage ──mapping messages, weighted──▶ mapping
//       ▲                                              │
//       └──────────── the newest map (LatestValue) ────┘       replies and snapshots: mapping ──▶ tracking
//
// One SPSC queue from tracking carries, in tracking's order, three kinds of request:
//   frame    PostFrame, at the start of every frame: "this is the newest frame". Never waits; when the queue is
//            nearly full the request is dropped (counted): tracking does not need a map of every frame.
//   hold     Hold, after a frame became the two-view initialisation's reference: its own map is kept until the
//            initial map message, whose first keyframe it weights. Only when tracking initialises inline (not
//            SystemOptions::init_on_second_core): the init worker makes its initial map from frames a few
//            frames back, whose maps the stage no longer has, so that map's two keyframes keep the weights their
//            frames were tracked with (from the newest map then) and count as keyframes_other_map.
//   message  Send (through SaliencyRelayPort, tracking's MappingPort): a MappingMessage with the frame being
//            tracked. A new keyframe's weights are replaced by those of its own frame's map, the initial map's two
//            keyframes by the held map and the map of the frame that completed it; then the message goes on to
//            mapping, in order.
//
// The schedule. The stage takes what is queued in one batch and, in order, computes the map of
//   - every frame a hold or a message refers to (every keyframe and every initialisation reference), and
//   - the newest frame request of the batch (a frame request followed by another one is skipped), when mapping
//     is idle (a request met while mapping is busy is skipped too).
// A message or hold for frame j is queued during frame j, before frame j + 1 is posted, so the frames computed are
// in increasing order: SalNavNet's frame correlation and adaptive EMA see a clip of the frames computed (the
// keyframes and as many others as the core allows), never a step back. Each map computed is published to tracking,
// whose pose-only weights come from the newest one, `age` frames older than the frame tracked (frames.csv).
// With a fast source (centre bias) that is every frame; with SalNavNet (about 15 ms a map) every few frames of an
// offline replay, every frame at EuRoC's 20 Hz in real time.
//
// Sharing the second core. Mapping and the stage never both compute for long: keyframes reach mapping through the
// stage, and a map tracking merely would like (a frame request) is only computed while mapping has nothing to
// do. So at any time the busy threads are tracking and at most one of mapping and saliency, as in the baseline
// they are tracking and mapping, and tracking keeps its core. (A background scheduling class, SCHED_IDLE, was
// tried first: on a loaded machine it starved the stage, and with it every keyframe, since keyframes pass through
// it; and an unprivileged thread cannot leave SCHED_IDLE again for the maps mapping waits on.) When pinning, the
// stage sits on mapping's core.
//
// Errors: a map that cannot be computed (maps:DIR with a missing or bad file) stops further maps; failure()
// returns the error, naming the frame, and System ends the run with it (the outputs up to that frame are written).
// Messages are forwarded regardless, so that mapping ends in a consistent state.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "runtime/core/trace.h"
#include "runtime/core/trajectory.h"
#include "runtime/map/messages.h"
#include "runtime/pipeline/latest_value.h"
#include "runtime/pipeline/spsc_queue.h"
#include "runtime/pipeline/stage_thread.h"
#include "runtime/saliency/keyframe_samples.h"
#include "runtime/saliency/keypoint_weights.h"
#include "runtime/saliency/saliency_source.h"
#include "runtime/tracking/mapping_client.h"

namespace attslam::slam {

// A frame as the stage sees it. The image shares the caller's pixels (cv::Mat reference counting, no copy): the
// caller must not write into an image it has handed to the stage. (cv::Mat's move constructor only moves
// pointers but is not declared noexcept in OpenCV 4.6; the queue needs nothrow moves, hence the wrapper.)
struct SaliencyFrame {
  std::int64_t index = -1;
  TimestampNs stamp = 0;
  cv::Mat image;

  SaliencyFrame() = default;
  SaliencyFrame(std::int64_t i, TimestampNs t, const cv::Mat& im) : index(i), stamp(t), image(im) {}
  SaliencyFrame(const SaliencyFrame&) = default;
  SaliencyFrame& operator=(const SaliencyFrame&) = default;
  SaliencyFrame(SaliencyFrame&& o) noexcept : index(o.index), stamp(o.stamp), image(std::move(o.image)) {}
  SaliencyFrame& operator=(SaliencyFrame&& o) noexcept {
    index = o.index;
    stamp = o.stamp;
    image = std::move(o.image);
    return *this;
  }
};

// What tracking reads: the newest map and the frame it is of.
struct PublishedSaliencyMap {
  std::int64_t frame_index = -1;
  cv::Mat map;  // CV_8UC1, the frame's size
};

struct SaliencyStageStats {
  std::int64_t maps = 0;                  // maps computed
  std::int64_t frames_skipped = 0;        // frame requests superseded by a newer one in the same batch
  std::int64_t frames_deferred = 0;       // frame requests skipped because mapping was busy
  std::int64_t frames_dropped = 0;        // frame requests not queued (queue nearly full)
  std::int64_t keyframes_own_map = 0;     // keyframes weighted from their own frame's map
  std::int64_t keyframes_other_map = 0;   // keyframes left with tracking's weights (no own map: see the .cc)
  std::vector<double> map_ms;             // per map computed, in order
  double cpu_s = 0;                       // CPU time of the stage thread over the run
  std::vector<saliency::KeyframeSaliencySample> keyframe_samples;  // a few keyframes' maps, for the run report
};

class SaliencyStage {
 public:
  using ForwardFn = std::function<void(map::MappingMessage&&)>;  // to mapping, on the stage thread
  using BusyFn = std::function<bool()>;                          // is mapping still handling what it got?

  // capacity: requests in the queue (rounded up to a power of two); forward: called in order with every message;
  // mapping_busy: polled before a map only tracking wants.
  SaliencyStage(std::unique_ptr<saliency::SaliencySource> source, const saliency::WeightOptions& weights,
                std::size_t capacity, ForwardFn forward, BusyFn mapping_busy);
  ~SaliencyStage();
  SaliencyStage(const SaliencyStage&) = delete;
  SaliencyStage& operator=(const SaliencyStage&) = delete;

  // Records each map computed as a slice on `track` (core/trace.h), null: off. Before Start; the stage thread is
  // then the track's only writer.
  void set_trace(trace::Track* track) { trace_ = track; }
  // Starts the stage thread (pinned to `core` if given). Once.
  Status Start(std::optional<int> core);
  // End of stream: the queued messages are handled and forwarded, frame requests left are skipped; joins.
  // Idempotent.
  void Stop();

  // Tracking thread.
  void PostFrame(SaliencyFrame frame);
  void Hold(SaliencyFrame frame);
  void Send(map::MappingMessage message, SaliencyFrame frame);
  const PublishedSaliencyMap* TakeLatest() { return latest_.TakeLatest(); }
  // The first error of the source, once one happened (acquire: the Status is complete when this returns it).
  std::optional<Status> failure() const;

  // After Stop.
  const SaliencyStageStats& stats() const { return stats_; }
  const std::string& source_name() const { return source_name_; }

 private:
  enum class Kind { kFrame, kHold, kMessage };
  struct Request {
    Kind kind = Kind::kFrame;
    SaliencyFrame frame;
    std::optional<map::MappingMessage> message;
  };

  void Run();
  void Handle(Request& request, const Request* next);
  bool EnsureMap(const SaliencyFrame& frame);  // last_map_ is frame's map afterwards, or false
  // Weighs a keyframe with `map`, the map of `frame` (the keyframe's own frame), and offers it to samples_.
  void Weigh(std::shared_ptr<const map::KeyFrameData>* keyframe, const cv::Mat& map, const SaliencyFrame* frame);

  std::unique_ptr<saliency::SaliencySource> source_;
  std::string source_name_;
  saliency::WeightOptions weights_;
  ForwardFn forward_;
  BusyFn mapping_busy_;
  pipeline::SpscQueue<Request> requests_;
  std::vector<Request> batch_;  // stage thread: what one wake-up took from the queue
  cv::Mat last_map_;            // stage thread: the map of frame last_index_
  std::int64_t last_index_ = -1;
  cv::Mat held_map_;            // stage thread: the initialisation reference's map, frame held_index_
  std::int64_t held_index_ = -1;
  pipeline::LatestValue<PublishedSaliencyMap> latest_;
  Status failure_status_;           // written once by the stage thread before failed_ is released
  std::atomic<bool> failed_{false};
  SaliencyStageStats stats_;        // stage thread until Stop
  saliency::KeyframeSaliencySamples samples_;  // stage thread; into stats_ at Stop
  std::int64_t dropped_ = 0;        // tracking thread; into stats_ at Stop
  std::optional<pipeline::StageThread> thread_;
  trace::Track* trace_ = nullptr;
};

// Tracking's MappingPort when saliency runs on the second core: messages go through the saliency stage (with the
// frame being tracked, set_frame), replies and snapshots come straight from mapping's link. Counts its own
// messages, as the link's AwaitReply cannot (pipeline/threaded_link.h, "Relayed").
template <typename Link>
class SaliencyRelayPort final : public tracking::MappingPort {
 public:
  SaliencyRelayPort(SaliencyStage* stage, Link* link) : stage_(stage), link_(link) {}

  void set_frame(const SaliencyFrame& frame) { frame_ = frame; }
  void Send(map::MappingMessage message) override {
    ++sent_;
    stage_->Send(std::move(message), frame_);
  }
  bool TryReceive(map::MappingReply* reply) override { return link_->TryReceive(reply); }
  map::MappingReply AwaitReply(std::uint64_t count) override {
    ATTSLAM_CHECK(count >= 1 && count <= sent_);
    return link_->AwaitProcessed(count);
  }
  bool TakeSnapshot(std::shared_ptr<const map::LocalMapSnapshot>* current) override {
    return link_->TakeSnapshot(current);
  }

 private:
  SaliencyStage* stage_;
  Link* link_;
  SaliencyFrame frame_;
  std::uint64_t sent_ = 0;
};

}  // namespace attslam::slam
