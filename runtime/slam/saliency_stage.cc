#include "runtime/slam/saliency_stage.h"

#include <algorithm>
#include <string>
#include <type_traits>
#include <variant>

#include "runtime/core/stopwatch.h"

namespace attslam::slam {
namespace {

// Frame requests may fill the queue only up to this many free slots: the rest is kept for holds and messages, so
// that tracking's Send does not wait behind frame requests.
constexpr std::size_t kReservedForMessages = 16;

}  // namespace

SaliencyStage::SaliencyStage(std::unique_ptr<saliency::SaliencySource> source, const saliency::WeightOptions& weights,
                             std::size_t capacity, ForwardFn forward, BusyFn mapping_busy)
    : source_(std::move(source)),
      weights_(weights),
      forward_(std::move(forward)),
      mapping_busy_(std::move(mapping_busy)),
      requests_(std::max(capacity, 2 * kReservedForMessages)) {
  ATTSLAM_CHECK(source_ != nullptr && forward_ != nullptr && mapping_busy_ != nullptr);
  source_name_ = source_->name();
  batch_.reserve(requests_.capacity());
  stats_.map_ms.reserve(8192);
}

SaliencyStage::~SaliencyStage() { Stop(); }

Status SaliencyStage::Start(std::optional<int> core) {
  ATTSLAM_CHECK(!thread_.has_value());
  Result<pipeline::StageThread> thread = pipeline::StageThread::Start(
      "attslam-saliency", core, [this](std::stop_token) { Run(); });
  if (!thread.ok()) return thread.status();
  thread_.emplace(std::move(*thread));
  return Status::Ok();
}

void SaliencyStage::Stop() {
  if (!thread_) return;
  requests_.Close();
  thread_->Join();
  thread_.reset();
  stats_.frames_dropped = dropped_;
  stats_.keyframe_samples = samples_.Picked();
}

void SaliencyStage::PostFrame(SaliencyFrame frame) {
  // size_approx on the producer side can only overstate the fill (the consumer's index only grows).
  if (requests_.size_approx() + kReservedForMessages >= requests_.capacity() ||
      !requests_.TryPush(Request{Kind::kFrame, std::move(frame), std::nullopt})) {
    ++dropped_;
  }
}

void SaliencyStage::Hold(SaliencyFrame frame) { requests_.Push(Request{Kind::kHold, std::move(frame), std::nullopt}); }

void SaliencyStage::Send(map::MappingMessage message, SaliencyFrame frame) {
  requests_.Push(Request{Kind::kMessage, std::move(frame), std::move(message)});
}

std::optional<Status> SaliencyStage::failure() const {
  if (!failed_.load(std::memory_order_acquire)) return std::nullopt;
  return failure_status_;
}

void SaliencyStage::Run() {
  Request request;
  while (requests_.Pop(&request)) {
    batch_.push_back(std::move(request));
    while (batch_.size() < batch_.capacity() && requests_.TryPop(&request)) batch_.push_back(std::move(request));
    for (std::size_t i = 0; i < batch_.size(); ++i) Handle(batch_[i], i + 1 < batch_.size() ? &batch_[i + 1] : nullptr);
    batch_.clear();  // releases the images and messages of the batch here, on the stage thread
  }
  stats_.cpu_s = pipeline::CurrentThreadCpuSeconds();
}

void SaliencyStage::Handle(Request& request, const Request* next) {
  switch (request.kind) {
    case Kind::kFrame:
      // Superseded by a newer frame, or the stream has ended (no one will read the map): skip.
      if ((next != nullptr && next->kind == Kind::kFrame) || requests_.is_closed()) {
        ++stats_.frames_skipped;
      } else if (next == nullptr && mapping_busy_()) {
        ++stats_.frames_deferred;  // the next frame request will find mapping idle, or be skipped in turn
      } else {
        EnsureMap(request.frame);  // needed (a hold or message follows), or the newest and the core is free
      }
      return;
    case Kind::kHold:
      if (EnsureMap(request.frame)) {
        last_map_.copyTo(held_map_);
        held_index_ = request.frame.index;
      }
      return;
    case Kind::kMessage: break;
  }
  map::MappingMessage& message = *request.message;
  if (auto* kf = std::get_if<map::NewKeyFrameMessage>(&message)) {
    // The keyframe is the frame being tracked when tracking sent it.
    if (kf->data->frame_index == request.frame.index && EnsureMap(request.frame)) {
      Weigh(&kf->data, last_map_, &request.frame);
    } else {
      ++stats_.keyframes_other_map;
    }
  } else if (auto* init = std::get_if<map::InitialMapMessage>(&message)) {
    // Keyframe 1 is the reference, held when it became one; keyframe 2 the frame that completed the map. The
    // held map is copied before EnsureMap replaces last_map_.
    if (held_index_ == init->kf1->frame_index) {
      Weigh(&init->kf1, held_map_, nullptr);  // its image is not kept: not a sample
    } else {
      ++stats_.keyframes_other_map;  // no hold reached the stage (cannot happen while System holds every reference)
    }
    if (init->kf2->frame_index == request.frame.index && EnsureMap(request.frame)) {
      Weigh(&init->kf2, last_map_, &request.frame);
    } else {
      ++stats_.keyframes_other_map;
    }
  }
  forward_(std::move(message));
}

bool SaliencyStage::EnsureMap(const SaliencyFrame& frame) {
  if (failed_.load(std::memory_order_relaxed)) return false;
  if (frame.index == last_index_) return true;
  const SteadyClock::time_point t0 = SteadyClock::now();
  if (Status s = source_->PredictAt(frame.image, frame.stamp, last_map_); !s.ok()) {
    failure_status_ = s.WithContext("saliency (" + source_name_ + ") of frame " + std::to_string(frame.index));
    failed_.store(true, std::memory_order_release);
    last_index_ = -1;
    return false;
  }
  last_index_ = frame.index;
  ++stats_.maps;
  double ms = 0;
  trace::EndStage(trace_, "saliency_map", frame.index, t0, &ms);
  stats_.map_ms.push_back(ms);
  PublishedSaliencyMap& slot = latest_.back();
  slot.frame_index = frame.index;
  last_map_.copyTo(slot.map);  // reuses the slot's buffer once it has the frame's size
  latest_.Publish();
  return true;
}

void SaliencyStage::Weigh(std::shared_ptr<const map::KeyFrameData>* keyframe, const cv::Mat& map,
                          const SaliencyFrame* frame) {
  // The keyframe data is immutable once made; the weighted keyframe is a copy (one per keyframe, not per frame).
  auto weighted = std::make_shared<map::KeyFrameData>(**keyframe);
  if (!saliency::KeypointWeights(map, weighted->features.keypoints, weights_, &weighted->weights).ok()) {
    ++stats_.keyframes_other_map;  // the map is the source's CV_8UC1 output: cannot happen
    return;
  }
  *keyframe = std::move(weighted);
  ++stats_.keyframes_own_map;
  if (frame != nullptr) samples_.Offer(frame->index, frame->image, map);
}

}  // namespace attslam::slam
