#include "runtime/slam/system.h"

#include <optional>
#include <string>
#include <utility>

#include "runtime/core/stopwatch.h"
#include "runtime/pipeline/synchronous_link.h"
#include "runtime/pipeline/threaded_link.h"

namespace attslam::slam {

Status SystemOptions::Validate() const {
  ATTSLAM_RETURN_IF_ERROR(tracking.Validate());
  ATTSLAM_RETURN_IF_ERROR(mapping.Validate());
  if (threads != 1 && threads != 2) {
    return Status::InvalidArgument("threads: expected 1 (synchronous) or 2 (tracking + mapping), got " +
                                   std::to_string(threads));
  }
  if (queue_capacity < 1) return Status::InvalidArgument("queue_capacity: expected >= 1");
  if (threads == 2 && saliency.kind != saliency::SaliencyKind::kNone) {
    // The tracking thread must never wait for the CNN, so with two threads saliency needs its own stage on the
    // second core, beside mapping: not built yet.
    return Status::Unsupported("saliency source " + saliency.ToString() +
                               " with two threads: the saliency stage on the second core is not built yet; "
                               "use --threads 1 (saliency then runs on every frame before tracking)");
  }
  return Status::Ok();
}

using MappingMessage = map::MappingMessage;
using MappingReply = map::MappingReply;
using Snapshot = map::LocalMapSnapshot;

// Synchronous: mapping runs inside the link's Send, on the caller's thread. Nothing can interrupt its BA
// (tracking is waiting in Send), so the mapper gets no flag.
struct System::SyncPipeline {
  SyncPipeline(const mapping::LocalMapperOptions& options, const Camera& camera,
               const frontend::ScalePyramid& pyramid, kernels::Isa isa)
      : link([this](MappingMessage&& message, bool more_pending) { mapper.Process(std::move(message), more_pending); }),
        mapper(options, camera, pyramid, isa,
               [this](std::shared_ptr<const Snapshot> s) { link.Publish(std::move(s)); }, nullptr) {}

  pipeline::SynchronousLink<MappingMessage, MappingReply, Snapshot> link;
  mapping::LocalMapper mapper;
};

// Threaded: mapping on the link's stage thread; the link's InterruptFlag goes to both stages.
struct System::ThreadedPipeline {
  ThreadedPipeline(const mapping::LocalMapperOptions& options, const Camera& camera,
                   const frontend::ScalePyramid& pyramid, kernels::Isa isa, int queue_capacity)
      : link(static_cast<std::size_t>(queue_capacity),
             [this](MappingMessage&& message, bool more_pending) { mapper.Process(std::move(message), more_pending); }),
        mapper(options, camera, pyramid, isa,
               [this](std::shared_ptr<const Snapshot> s) { link.Publish(std::move(s)); }, &link.interrupt()) {}
  // The stage thread calls into mapper, which is destroyed before link: stop the thread first.
  ~ThreadedPipeline() { link.Stop(); }

  pipeline::ThreadedLink<MappingMessage, MappingReply, Snapshot> link;
  mapping::LocalMapper mapper;
};

Result<std::unique_ptr<System>> System::Create(const SystemOptions& options, const Camera& camera) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  ATTSLAM_ASSIGN_OR_RETURN(const kernels::Isa isa, kernels::IsaFromEnvironment());
  const frontend::ScalePyramid pyramid =
      frontend::ScalePyramid::Make(options.tracking.orb.levels, options.tracking.orb.scale_factor);
  std::unique_ptr<System> system(new System());
  tracking::MappingPort* port = nullptr;
  pipeline::InterruptFlag* ba_interrupt = nullptr;
  if (options.threads == 1) {
    system->sync_ = std::make_unique<SyncPipeline>(options.mapping, camera, pyramid, isa);
    port = &system->sync_->link;
  } else {
    system->threaded_ =
        std::make_unique<ThreadedPipeline>(options.mapping, camera, pyramid, isa, options.queue_capacity);
    ATTSLAM_RETURN_IF_ERROR(
        system->threaded_->link.Start("attslam-mapping", options.pin_cores ? std::optional<int>(1) : std::nullopt));
    port = &system->threaded_->link;
    ba_interrupt = &system->threaded_->link.interrupt();
  }
  ATTSLAM_ASSIGN_OR_RETURN(system->tracker_, tracking::Tracker::Create(options.tracking, camera, port, ba_interrupt));
  ATTSLAM_ASSIGN_OR_RETURN(system->saliency_, saliency::MakeSaliencySource(options.saliency, options.model_dir, isa));
  return system;
}

System::~System() { Finish(); }

Result<tracking::FrameResult> System::ProcessFrame(const cv::Mat& image, std::int64_t index, TimestampNs stamp) {
  ATTSLAM_CHECK(!finished_);
  if (!saliency_) return tracker_->Track(image, index, stamp);
  // Synchronous: this frame's own map, so the weights of its pose and, if it becomes a keyframe, of every BA that
  // observes it come from the frame itself (age 0).
  const SteadyClock::time_point t0 = SteadyClock::now();
  if (Status s = saliency_->PredictAt(image, stamp, saliency_map_); !s.ok()) {
    return s.WithContext("saliency (" + saliency_->name() + ") of frame " + std::to_string(index));
  }
  const double saliency_ms = MsSince(t0);
  const tracking::FrameSaliency frame_saliency{&saliency_map_, 0};
  Result<tracking::FrameResult> result = tracker_->Track(image, index, stamp, &frame_saliency);
  if (result.ok()) {  // on the tracking thread, so part of the frame's tracking time
    result->timings.saliency_ms = saliency_ms;
    result->timings.total_ms += saliency_ms;
  }
  return result;
}

void System::Finish() {
  if (finished_) return;
  finished_ = true;
  if (threaded_) threaded_->link.Stop();
}

const mapping::LocalMapper& System::mapper() const { return sync_ ? sync_->mapper : threaded_->mapper; }
std::vector<mapping::KeyFrameRecord> System::KeyFrames() const { return mapper().KeyFrames(); }
const mapping::MappingStats& System::mapping_stats() const { return mapper().stats(); }
int System::map_points() const { return mapper().map_points(); }
int System::resets() const { return tracker_->resets(); }

}  // namespace attslam::slam
