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
  if (saliency_queue_capacity < 32) return Status::InvalidArgument("saliency_queue_capacity: expected >= 32");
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

// Threaded: mapping on the link's stage thread; the link's InterruptFlag goes to both stages. With a saliency
// source, the saliency stage sits between tracking and the link (saliency_stage.h): tracking's port is then the
// relay, and the link's reply channel holds what the stage can keep in flight too (its queue and one batch).
struct System::ThreadedPipeline {
  using Link = pipeline::ThreadedLink<MappingMessage, MappingReply, Snapshot>;

  ThreadedPipeline(const SystemOptions& options, const Camera& camera, const frontend::ScalePyramid& pyramid,
                   kernels::Isa isa, std::unique_ptr<saliency::SaliencySource> source)
      : link(static_cast<std::size_t>(options.queue_capacity),
             [this](MappingMessage&& message, bool more_pending) { mapper.Process(std::move(message), more_pending); },
             source ? static_cast<std::size_t>(options.queue_capacity + 2 * options.saliency_queue_capacity + 4) : 0),
        mapper(options.mapping, camera, pyramid, isa,
               [this](std::shared_ptr<const Snapshot> s) { link.Publish(std::move(s)); }, &link.interrupt()) {
    if (source) {
      saliency = std::make_unique<SaliencyStage>(std::move(source), options.tracking.weights,
                                                 static_cast<std::size_t>(options.saliency_queue_capacity),
                                                 [this](MappingMessage&& m) {
                                                   ++forwarded;
                                                   link.Send(std::move(m));
                                                 },
                                                 [this] { return link.processed() < forwarded; });
      relay = std::make_unique<SaliencyRelayPort<Link>>(saliency.get(), &link);
    }
  }
  // The stage threads call into mapper (and the saliency stage into link): stop them upstream first.
  ~ThreadedPipeline() {
    if (saliency) saliency->Stop();
    link.Stop();
  }
  Status Start(std::optional<int> mapping_core, std::optional<int> saliency_core) {
    ATTSLAM_RETURN_IF_ERROR(link.Start("attslam-mapping", mapping_core));
    if (saliency) ATTSLAM_RETURN_IF_ERROR(saliency->Start(saliency_core));
    return Status::Ok();
  }
  void Stop() {
    if (saliency) saliency->Stop();
    link.Stop();
  }
  tracking::MappingPort* port() { return relay ? static_cast<tracking::MappingPort*>(relay.get()) : &link; }

  Link link;
  mapping::LocalMapper mapper;
  std::unique_ptr<SaliencyStage> saliency;  // null without a saliency source
  std::uint64_t forwarded = 0;              // saliency stage thread: messages it handed to link
  std::unique_ptr<SaliencyRelayPort<Link>> relay;
};

Result<std::unique_ptr<System>> System::Create(const SystemOptions& options, const Camera& camera,
                                               trace::Recorder* trace) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  ATTSLAM_ASSIGN_OR_RETURN(const kernels::Isa isa, kernels::IsaFromEnvironment());
  const frontend::ScalePyramid pyramid =
      frontend::ScalePyramid::Make(options.tracking.orb.levels, options.tracking.orb.scale_factor);
  std::unique_ptr<System> system(new System());
  tracking::MappingPort* port = nullptr;
  pipeline::InterruptFlag* ba_interrupt = nullptr;
  if (trace != nullptr) system->trace_ = trace->AddTrack("tracking");
  trace::Track* init_track = nullptr;  // the init worker's (threaded mode)
  if (options.threads == 1) {
    system->sync_ = std::make_unique<SyncPipeline>(options.mapping, camera, pyramid, isa);
    system->sync_->mapper.set_trace(system->trace_);  // mapping runs on the tracking thread
    port = &system->sync_->link;
  }
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<saliency::SaliencySource> source,
                           saliency::MakeSaliencySource(options.saliency, options.model_dir, isa));
  if (options.threads == 1) {
    system->saliency_ = std::move(source);
  } else {
    system->threaded_ = std::make_unique<ThreadedPipeline>(options, camera, pyramid, isa, std::move(source));
    if (trace != nullptr) {
      system->threaded_->mapper.set_trace(trace->AddTrack("mapping"));
      if (system->threaded_->saliency) system->threaded_->saliency->set_trace(trace->AddTrack("saliency"));
      if (options.init_on_second_core) init_track = trace->AddTrack("initialisation");
    }
    ATTSLAM_RETURN_IF_ERROR(system->threaded_->Start(options.mapping_core, options.saliency_core));
    port = system->threaded_->port();
    ba_interrupt = &system->threaded_->link.interrupt();
  }
  ATTSLAM_ASSIGN_OR_RETURN(system->tracker_, tracking::Tracker::Create(options.tracking, camera, port, ba_interrupt));
  system->tracker_->set_trace(system->trace_);
  if (options.threads == 2 && options.init_on_second_core) {
    ATTSLAM_RETURN_IF_ERROR(system->tracker_->StartInitWorker(options.mapping_core, init_track));
  }
  return system;
}

System::~System() { Finish(); }

Result<tracking::FrameResult> System::ProcessFrame(const cv::Mat& image, std::int64_t index, TimestampNs stamp) {
  ATTSLAM_CHECK(!finished_);
  const SteadyClock::time_point t0 = SteadyClock::now();
  Result<tracking::FrameResult> result = ProcessFrameStages(image, index, stamp);
  if (trace_ != nullptr && result.ok()) {
    const SteadyClock::time_point end = SteadyClock::now();
    trace_->Slice("frame", t0, end, index,
                  {{"tracked", result->tracked ? 1.0 : 0.0},
                   {"keyframe", result->keyframe ? 1.0 : 0.0},
                   {"inliers", static_cast<double>(result->matches)},
                   {"local_map_points", static_cast<double>(result->local_map_points)}});
    if (result->tracked) {
      trace_->Counter("inliers", result->matches, end);
      trace_->Counter("map_points", result->map_points, end);
    }
  }
  return result;
}

Result<tracking::FrameResult> System::ProcessFrameStages(const cv::Mat& image, std::int64_t index, TimestampNs stamp) {
  if (threaded_ && threaded_->saliency) return ProcessWithSaliencyStage(image, index, stamp);
  if (!saliency_) return tracker_->Track(image, index, stamp);
  // Synchronous: this frame's own map, so the weights of its pose and, if it becomes a keyframe, of every BA that
  // observes it come from the frame itself (age 0).
  const SteadyClock::time_point t0 = SteadyClock::now();
  if (Status s = saliency_->PredictAt(image, stamp, saliency_map_); !s.ok()) {
    return s.WithContext("saliency (" + saliency_->name() + ") of frame " + std::to_string(index));
  }
  double saliency_ms = 0;
  trace::EndStage(trace_, "saliency_map", index, t0, &saliency_ms);
  const tracking::FrameSaliency frame_saliency{&saliency_map_, 0};
  Result<tracking::FrameResult> result = tracker_->Track(image, index, stamp, &frame_saliency);
  if (result.ok()) {  // on the tracking thread, so part of the frame's tracking time
    result->timings.saliency_ms = saliency_ms;
    result->timings.total_ms += saliency_ms;
    if (result->keyframe) saliency_samples_.Offer(index, image, saliency_map_);
  }
  return result;
}

Result<tracking::FrameResult> System::ProcessWithSaliencyStage(const cv::Mat& image, std::int64_t index,
                                                               TimestampNs stamp) {
  SaliencyStage& stage = *threaded_->saliency;
  if (std::optional<Status> failure = stage.failure()) return *failure;  // names the frame whose map failed
  const SteadyClock::time_point t0 = SteadyClock::now();
  const SaliencyFrame frame(index, stamp, image);
  threaded_->relay->set_frame(frame);  // the frame any message sent while tracking it is about
  stage.PostFrame(frame);
  tracking::FrameSaliency newest;
  const PublishedSaliencyMap* published = stage.TakeLatest();
  if (published != nullptr) newest = {&published->map, static_cast<int>(index - published->frame_index)};
  double handoff_ms = 0;  // the tracking thread's share of saliency: post, take, nothing more
  trace::EndStage(trace_, "saliency_handoff", index, t0, &handoff_ms,
                  {{"map_age_frames", published ? static_cast<double>(newest.age_frames) : -1.0}});
  Result<tracking::FrameResult> result = tracker_->Track(image, index, stamp, published ? &newest : nullptr);
  if (result.ok()) {
    result->timings.saliency_ms = handoff_ms;
    result->timings.total_ms += handoff_ms;
  }
  // A frame that just became the initialisation's reference will be keyframe 1 of the map if it succeeds.
  if (const std::optional<std::int64_t> reference = tracker_->init_reference(); reference && *reference == index) {
    stage.Hold(frame);
  }
  return result;
}

void System::Finish() {
  if (finished_) return;
  finished_ = true;
  if (tracker_) tracker_->DrainInitWorker();  // every frame handed to the worker gets its step in frames.csv
  if (threaded_) threaded_->Stop();
}

std::vector<saliency::KeyframeSaliencySample> System::SaliencySamples() const {
  if (const SaliencyStageStats* st = saliency_stage_stats()) return st->keyframe_samples;
  return saliency_samples_.Picked();
}

const SaliencyStageStats* System::saliency_stage_stats() const {
  return threaded_ && threaded_->saliency ? &threaded_->saliency->stats() : nullptr;
}
std::optional<Status> System::saliency_failure() const {
  return threaded_ && threaded_->saliency ? threaded_->saliency->failure() : std::nullopt;
}
double System::mapping_cpu_s() const { return threaded_ ? threaded_->link.stage_cpu_s() : 0.0; }

const mapping::LocalMapper& System::mapper() const { return sync_ ? sync_->mapper : threaded_->mapper; }
std::vector<mapping::KeyFrameRecord> System::KeyFrames() const { return mapper().KeyFrames(); }
const mapping::MappingStats& System::mapping_stats() const { return mapper().stats(); }
int System::map_points() const { return mapper().map_points(); }
int System::resets() const { return tracker_->resets(); }

}  // namespace attslam::slam
