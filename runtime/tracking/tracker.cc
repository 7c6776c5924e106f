#include "runtime/tracking/tracker.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "runtime/core/stopwatch.h"

namespace attslam::tracking {

std::string_view TrackingStateName(TrackingState state) {
  switch (state) {
    case TrackingState::kNotInitialized: return "not_initialized";
    case TrackingState::kOk: return "ok";
    case TrackingState::kLost: return "lost";
  }
  return "unknown";
}

Status TrackerOptions::Validate() const {
  ATTSLAM_RETURN_IF_ERROR(orb.Validate());
  ATTSLAM_RETURN_IF_ERROR(two_view.Validate());
  ATTSLAM_RETURN_IF_ERROR(pose.Validate());
  ATTSLAM_RETURN_IF_ERROR(keyframes.Validate());
  if (init_feature_factor < 1 || init_feature_factor > 10) {
    return Status::InvalidArgument("tracking.init_feature_factor: expected 1..10, got " +
                                   std::to_string(init_feature_factor));
  }
  if (init_min_features < 8 || init_min_matches < 8) {
    return Status::InvalidArgument("tracking.init_min_features / init_min_matches: expected >= 8");
  }
  if (!(motion_search_radius > 0 && reference_search_radius > 0 && lost_search_radius > 0 &&
        init_search_window > 0)) {
    return Status::InvalidArgument("tracking search radii: expected > 0");
  }
  if (lost_frames_before_reset < 1) return Status::InvalidArgument("tracking.lost_frames_before_reset: expected >= 1");
  return Status::Ok();
}

void Tracker::Frame::ClearMatches() {
  point_slot.assign(features.size(), -1);
  outlier.assign(features.size(), 0);
}

int Tracker::Frame::NumMatches() const {
  int n = 0;
  for (std::size_t i = 0; i < point_slot.size(); ++i) n += point_slot[i] >= 0 && !outlier[i];
  return n;
}

Result<std::unique_ptr<Tracker>> Tracker::Create(const TrackerOptions& options, const Camera& camera,
                                                 MappingLink* link) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  ATTSLAM_CHECK(link != nullptr);
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<frontend::FeatureExtractor> extractor,
                           frontend::FeatureExtractor::Create(options.orb, camera));
  OrbOptions init_orb = options.orb;
  init_orb.features *= options.init_feature_factor;
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<frontend::FeatureExtractor> init_extractor,
                           frontend::FeatureExtractor::Create(init_orb, camera));
  return std::unique_ptr<Tracker>(
      new Tracker(options, camera, link, std::move(extractor), std::move(init_extractor)));
}

Tracker::Tracker(const TrackerOptions& options, const Camera& camera, MappingLink* link,
                 std::unique_ptr<frontend::FeatureExtractor> extractor,
                 std::unique_ptr<frontend::FeatureExtractor> init_extractor)
    : options_(options),
      camera_(camera),
      link_(link),
      extractor_(std::move(extractor)),
      init_extractor_(std::move(init_extractor)),
      matcher_(kernels::orb::SelectHammingKernels(extractor_->isa())),
      keyframe_decision_(options.keyframes) {}

Tracker::~Tracker() = default;

Result<FrameResult> Tracker::Track(const cv::Mat& image, std::int64_t index, TimestampNs stamp) {
  const SteadyClock::time_point t0 = SteadyClock::now();
  FrameResult result;
  result.index = index;
  result.stamp = stamp;
  current_.index = index;
  current_.stamp = stamp;
  frontend::FeatureExtractor& extractor =
      state_ == TrackingState::kNotInitialized ? *init_extractor_ : *extractor_;
  ATTSLAM_RETURN_IF_ERROR(extractor.Extract(image, &current_.features));
  current_.ClearMatches();
  result.timings.orb_ms = MsSince(t0);

  TakeNewSnapshot();

  if (state_ == TrackingState::kNotInitialized) {
    Initialize(&result);
  } else {
    bool ok = false;
    if (state_ == TrackingState::kOk) {
      if (has_velocity_) {
        ok = TrackWithMotionModel(&result);
        if (ok) result.method = "motion";
      }
      if (!ok) {
        ok = TrackReferenceKeyFrame(options_.reference_search_radius, &result);
        if (ok) result.method = "reference";
      }
    } else {
      ok = TrackReferenceKeyFrame(options_.lost_search_radius, &result);
      if (ok) result.method = "recovery";
    }
    if (ok) ok = TrackLocalMap(&result);
    if (ok) {
      if (state_ == TrackingState::kLost) {
        result.recovered_here = true;
        last_recovery_frame_ = index;
      }
      state_ = TrackingState::kOk;
      lost_frames_ = 0;
      if (last_valid_) {
        velocity_ = current_.T_c_w * last_.T_c_w.inverse();
        has_velocity_ = true;
      }
      result.tracked = true;
      result.T_c_w = current_.T_c_w;
      current_.StoreIds(*snapshot_);
      const int ref_slot = ReferenceKeyFrameSlot();
      if (ref_slot >= 0) {
        result.reference_kf = snapshot_->keyframes[ref_slot].id;
        result.T_c_r = current_.T_c_w * snapshot_->keyframes[ref_slot].T_c_w.inverse();
      }
      const SteadyClock::time_point tk = SteadyClock::now();
      MaybeInsertKeyFrame(&result);
      result.timings.keyframe_ms = MsSince(tk) - result.timings.mapping_ms;
      if (result.keyframe) {
        result.reference_kf = reference_kf_;  // the keyframe this frame just became
        result.T_c_r = SE3d();
      }
    } else {
      result.method = "";
      has_velocity_ = false;
      if (state_ == TrackingState::kOk) lost_frames_ = 0;
      state_ = TrackingState::kLost;
      ++lost_frames_;
      const int map_keyframes = snapshot_ ? snapshot_->map_keyframes : 0;
      if (lost_frames_ >= options_.lost_frames_before_reset || map_keyframes <= 5) Reset(&result);
    }
  }
  // The last frame keeps its pose when tracking fails (the recovery search starts from it), but not its matches.
  if (result.tracked || result.initialized_here) {
    std::swap(last_, current_);
    last_valid_ = true;
  } else if (state_ != TrackingState::kLost) {
    last_valid_ = false;
  }
  result.state = state_;
  result.map_id = map_id_;
  result.timings.total_ms = MsSince(t0);
  return result;
}

void Tracker::TakeNewSnapshot() {
  if (!link_->TakeSnapshot(&snapshot_)) return;
  const std::size_t n = snapshot_->points.size();
  visible_.assign(n, 0);
  found_.assign(n, 0);
  point_mark_.assign(n, 0);
  keyframe_votes_.assign(snapshot_->keyframes.size(), 0);
  // The last frame's matches refer to the previous snapshot's slots: carry them over by point id. Points the
  // new snapshot does not hold (culled, merged, or out of the local window) are dropped.
  if (!last_valid_ || snapshot_->map_id != map_id_) return;
  for (std::size_t i = 0; i < last_.point_slot.size(); ++i) {
    if (last_.point_slot[i] < 0) continue;
    last_.point_slot[i] = snapshot_->PointSlot(last_.point_id[i]);
  }
}

}  // namespace attslam::tracking

namespace attslam::tracking {

void Tracker::Frame::StoreIds(const map::LocalMapSnapshot& snapshot) {
  point_id.assign(point_slot.size(), map::kNoId);
  for (std::size_t i = 0; i < point_slot.size(); ++i) {
    if (point_slot[i] >= 0 && !outlier[i]) point_id[i] = snapshot.points[point_slot[i]].id;
  }
}

std::shared_ptr<map::KeyFrameData> Tracker::MakeKeyFrameData(const Frame& frame) {
  auto data = std::make_shared<map::KeyFrameData>();
  data->id = next_keyframe_id_++;
  data->frame_index = frame.index;
  data->stamp = frame.stamp;
  data->features = frame.features;
  data->weights.assign(frame.features.size(), 1.0f);  // baseline; saliency sources replace these (seam)
  return data;
}

}  // namespace attslam::tracking

namespace attslam::tracking {

void Tracker::MaybeInsertKeyFrame(FrameResult* result) {
  const int ref_slot = ReferenceKeyFrameSlot();
  if (ref_slot < 0) return;
  const map::SnapshotKeyFrame& ref = snapshot_->keyframes[ref_slot];
  KeyFrameInputs in;
  in.frame_index = current_.index;
  in.last_keyframe_frame = last_keyframe_frame_;
  in.last_recovery_frame = last_recovery_frame_;
  in.map_keyframes = snapshot_->map_keyframes;
  in.reference_points_2 = ref.points_with_2_observations;
  in.reference_points_3 = ref.points_with_3_observations;
  in.inliers = result->matches;
  in.mapping_idle = link_->AcceptsKeyFrames();
  in.pose_log_det_covariance = last_pose_result_.covariance_valid ? last_pose_result_.log_det_covariance : 0.0;
  const KeyFrameVerdict verdict = keyframe_decision_.Decide(in);
  if (verdict == KeyFrameVerdict::kWantedButMappingBusy) link_->InterruptBundleAdjustment();
  if (verdict != KeyFrameVerdict::kInsert) return;

  map::NewKeyFrameMessage message;
  message.map_id = map_id_;
  std::shared_ptr<map::KeyFrameData> data = MakeKeyFrameData(current_);
  const map::KeyFrameId id = data->id;
  message.data = std::move(data);
  message.T_c_w = current_.T_c_w;
  message.point_ids.assign(current_.point_slot.size(), map::kNoId);
  for (std::size_t k = 0; k < current_.point_slot.size(); ++k) {
    const int s = current_.point_slot[k];
    if (s >= 0) message.point_ids[k] = snapshot_->points[s].id;
  }
  for (std::size_t s = 0; s < visible_.size(); ++s) {
    if (visible_[s] == 0 && found_[s] == 0) continue;
    message.visibility.push_back({snapshot_->points[s].id, visible_[s], found_[s]});
    visible_[s] = 0;
    found_[s] = 0;
  }
  const SteadyClock::time_point ts = SteadyClock::now();
  link_->Send(std::move(message));
  result->timings.mapping_ms += MsSince(ts);
  last_keyframe_frame_ = current_.index;
  reference_kf_ = id;
  result->keyframe = true;
}

void Tracker::Reset(FrameResult* result) {
  ++resets_;
  ++map_id_;
  link_->Send(map::ResetMessage{map_id_});
  state_ = TrackingState::kNotInitialized;
  init_started_ = false;
  has_velocity_ = false;
  last_valid_ = false;
  lost_frames_ = 0;
  reference_kf_ = map::kNoId;
  result->reset_here = true;
}

}  // namespace attslam::tracking
