#include "runtime/tracking/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace attslam::tracking {

namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr double kViewingCosLimit = 0.5;  // ORB-SLAM's isInFrustum: at most 60 degrees from the mean view

}  // namespace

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
  init_orb.features *= 2;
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
  const Clock::time_point t0 = Clock::now();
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
      const Clock::time_point tk = Clock::now();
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

void Tracker::Initialize(FrameResult* result) {
  const Clock::time_point tm = Clock::now();
  const int n = static_cast<int>(current_.features.size());
  if (!init_started_) {
    if (n > options_.init_min_features) {
      init_frame_.index = current_.index;
      init_frame_.stamp = current_.stamp;
      init_frame_.features = current_.features;
      init_prev_matched_ = current_.features.undistorted;
      init_started_ = true;
    }
    result->timings.matching_ms = MsSince(tm);
    return;
  }
  if (n <= options_.init_min_features) {
    init_started_ = false;
    return;
  }
  const int matches = matcher_.SearchForInitialization(init_frame_.features, current_.features, &init_prev_matched_,
                                                       options_.init_search_window, 0.9, &init_matches_);
  result->timings.matching_ms = MsSince(tm);
  if (matches < options_.init_min_matches) {
    init_started_ = false;
    return;
  }
  two_view_matches_.clear();
  for (std::size_t i = 0; i < init_matches_.size(); ++i) {
    if (init_matches_[i] >= 0) two_view_matches_.push_back({static_cast<int>(i), init_matches_[i]});
  }
  const Clock::time_point tg = Clock::now();
  Result<geometry::TwoViewResult> two_view =
      geometry::InitializeTwoView(options_.two_view, camera_.K(), init_frame_.features.undistorted,
                                  current_.features.undistorted, two_view_matches_);
  result->timings.pose_ms += MsSince(tg);
  // An error here means inconsistent inputs, which Track() does not produce; treat it as a failed attempt.
  if (!two_view.ok() || two_view->model == geometry::TwoViewModel::kNone) return;

  map::InitialMapMessage message;
  message.map_id = map_id_;
  message.kf1 = MakeKeyFrameData(init_frame_);
  std::shared_ptr<map::KeyFrameData> kf2 = MakeKeyFrameData(current_);
  const map::KeyFrameId kf2_id = kf2->id;
  message.kf2 = std::move(kf2);
  message.T_c2_w = two_view->T_c2_c1;
  for (std::size_t m = 0; m < two_view_matches_.size(); ++m) {
    if (!two_view->triangulated[m]) continue;
    message.points_w.push_back(two_view->points_c1[m]);
    message.keypoints.emplace_back(two_view_matches_[m].i1, two_view_matches_[m].i2);
  }
  const Clock::time_point ts = Clock::now();
  link_->Send(std::move(message));
  link_->WaitUntilProcessed();
  result->timings.mapping_ms += MsSince(ts);
  TakeNewSnapshot();
  const int slot = snapshot_ && snapshot_->map_id == map_id_ ? snapshot_->KeyFrameSlot(kf2_id) : -1;
  init_started_ = false;
  if (slot < 0) return;  // mapping found too few points after the initial BA and dropped the map

  const map::SnapshotKeyFrame& kf = snapshot_->keyframes[slot];
  current_.T_c_w = kf.T_c_w;
  current_.point_slot = kf.point_slot;
  current_.outlier.assign(current_.point_slot.size(), 0);
  current_.StoreIds(*snapshot_);
  reference_kf_ = kf.id;
  last_keyframe_frame_ = current_.index;
  state_ = TrackingState::kOk;
  has_velocity_ = false;
  result->initialized_here = true;
  result->tracked = true;
  result->keyframe = true;
  result->method = "init";
  result->T_c_w = current_.T_c_w;
  result->reference_kf = kf.id;
  result->matches = current_.NumMatches();
}

int Tracker::ReferenceKeyFrameSlot() const {
  if (!snapshot_ || snapshot_->map_id != map_id_ || snapshot_->keyframes.empty()) return -1;
  const int slot = snapshot_->KeyFrameSlot(reference_kf_);
  return slot >= 0 ? slot : snapshot_->reference_slot;
}

bool Tracker::Project(const Eigen::Vector3d& p_w, const SE3d& T_c_w, Eigen::Vector3d* p_c,
                      Eigen::Vector2d* uv) const {
  *p_c = T_c_w * p_w;
  if (p_c->z() <= 0) return false;
  const double inv_z = 1.0 / p_c->z();
  *uv = Eigen::Vector2d(camera_.fx() * p_c->x() * inv_z + camera_.cx(), camera_.fy() * p_c->y() * inv_z + camera_.cy());
  const ImageBounds& b = extractor_->bounds();
  return uv->x() >= b.min_x && uv->x() < b.max_x && uv->y() >= b.min_y && uv->y() < b.max_y;
}

int Tracker::ApplyMatches() {
  int n = 0;
  for (std::size_t k = 0; k < keypoint_to_ref_.size(); ++k) {
    const int r = keypoint_to_ref_[k];
    if (r < 0 || current_.point_slot[k] >= 0) continue;
    current_.point_slot[k] = ref_slot_[r];
    current_.outlier[k] = 0;
    ++n;
  }
  return n;
}

bool Tracker::TrackWithMotionModel(FrameResult* result) {
  if (!last_valid_ || !snapshot_) return false;
  const Clock::time_point tm = Clock::now();
  const frontend::ScalePyramid& pyramid = extractor_->pyramid();
  current_.T_c_w = velocity_ * last_.T_c_w;
  matching::ProjectionSearchOptions search;
  search.max_distance = matching::kHighThreshold;
  search.ratio = 1.0;  // ORB-SLAM has no ratio test against the last frame: the window is small
  search.ratio_only_same_level = false;
  search.check_orientation = true;
  int matches = 0;
  for (int attempt = 1; attempt <= 2 && matches < options_.motion_min_matches; ++attempt) {
    current_.ClearMatches();
    refs_.clear();
    ref_slot_.clear();
    const double radius = options_.motion_search_radius * attempt;
    for (std::size_t i = 0; i < last_.point_slot.size(); ++i) {
      const int s = last_.point_slot[i];
      if (s < 0 || last_.outlier[i]) continue;
      const map::SnapshotPoint& point = snapshot_->points[s];
      Eigen::Vector3d p_c;
      Eigen::Vector2d uv;
      if (!Project(point.p_w, current_.T_c_w, &p_c, &uv)) continue;
      const kernels::orb::Keypoint& kp = last_.features.keypoints[i];
      matching::ProjectedFeature ref;
      ref.uv = uv;
      ref.radius = radius * pyramid.scale[kp.level];
      ref.min_level = std::max(0, kp.level - 1);
      ref.max_level = kp.level + 1;
      ref.descriptor = point.descriptor.data();
      ref.angle = kp.angle;
      refs_.push_back(ref);
      ref_slot_.push_back(s);
    }
    keypoint_to_ref_.assign(current_.features.size(), matching::kNoMatch);
    matcher_.SearchByProjection(current_.features, refs_, search, &keypoint_to_ref_);
    matches = ApplyMatches();
  }
  result->timings.matching_ms += MsSince(tm);
  if (matches < options_.motion_min_matches) return false;
  return OptimizePose(result) >= options_.min_inliers_after_pose;
}

void Tracker::ProjectReferenceKeyFrame(const map::SnapshotKeyFrame& kf, const SE3d& T_c_w, double radius) {
  const frontend::FrameFeatures& features = kf.data->features;
  for (std::size_t i = 0; i < kf.point_slot.size(); ++i) {
    const int s = kf.point_slot[i];
    if (s < 0) continue;
    Eigen::Vector3d p_c;
    Eigen::Vector2d uv;
    if (!Project(snapshot_->points[s].p_w, T_c_w, &p_c, &uv)) continue;
    const kernels::orb::Keypoint& kp = features.keypoints[i];
    matching::ProjectedFeature ref;
    ref.uv = uv;
    ref.radius = radius;
    ref.min_level = std::max(0, kp.level - 2);
    ref.max_level = kp.level + 2;
    ref.descriptor = features.descriptor(i);
    ref.angle = kp.angle;
    refs_.push_back(ref);
    ref_slot_.push_back(s);
  }
}

bool Tracker::TrackReferenceKeyFrame(double radius, FrameResult* result) {
  const int slot = ReferenceKeyFrameSlot();
  if (slot < 0) return false;
  const Clock::time_point tm = Clock::now();
  // Without a motion model the best guess is the last pose; the window is wide enough for the motion a
  // failed motion model implies. (ORB-SLAM matches by bag-of-words here, without any position prior.)
  current_.T_c_w = last_.T_c_w;
  current_.ClearMatches();
  refs_.clear();
  ref_slot_.clear();
  ProjectReferenceKeyFrame(snapshot_->keyframes[slot], current_.T_c_w, radius);
  matching::ProjectionSearchOptions search;
  search.max_distance = matching::kLowThreshold;
  search.ratio = 0.7;
  search.ratio_only_same_level = false;
  search.check_orientation = true;
  keypoint_to_ref_.assign(current_.features.size(), matching::kNoMatch);
  matcher_.SearchByProjection(current_.features, refs_, search, &keypoint_to_ref_);
  const int matches = ApplyMatches();
  result->timings.matching_ms += MsSince(tm);
  if (matches < options_.reference_min_matches) return false;
  return OptimizePose(result) >= options_.min_inliers_after_pose;
}

}  // namespace attslam::tracking

namespace attslam::tracking {

int Tracker::OptimizePose(FrameResult* result) {
  const Clock::time_point tp = Clock::now();
  const frontend::ScalePyramid& pyramid = extractor_->pyramid();
  pose_observations_.clear();
  pose_keypoints_.clear();
  for (std::size_t k = 0; k < current_.point_slot.size(); ++k) {
    const int s = current_.point_slot[k];
    if (s < 0) continue;
    kernels::ba::PoseObservation obs;
    obs.p_w = snapshot_->points[s].p_w;
    obs.uv = current_.features.undistorted[k];
    obs.information = pyramid.inv_sigma2[current_.features.level(k)];
    obs.weight = 1.0;
    pose_observations_.push_back(obs);
    pose_keypoints_.push_back(static_cast<int>(k));
  }
  int inliers = 0;
  if (pose_observations_.size() >= 3) {
    kernels::ba::Camera camera;
    camera.q_c_w = current_.T_c_w.unit_quaternion();
    camera.t_c_w = current_.T_c_w.translation();
    camera.intrinsics = {camera_.fx(), camera_.fy(), camera_.cx(), camera_.cy()};
    Result<kernels::ba::PoseOptimizerResult> solved = kernels::ba::OptimizePose(options_.pose, &camera,
                                                                                 &pose_observations_);
    if (solved.ok()) {
      current_.T_c_w = SE3d(camera.q_c_w, camera.t_c_w);
      last_pose_result_ = std::move(*solved);
      for (std::size_t o = 0; o < pose_observations_.size(); ++o) {
        const int k = pose_keypoints_[o];
        if (pose_observations_[o].outlier) {
          current_.point_slot[k] = -1;  // ORB-SLAM discards outliers after each pose optimisation
        } else {
          ++inliers;
        }
      }
    }
  }
  result->timings.pose_ms += MsSince(tp);
  result->matches = inliers;
  return inliers;
}

bool Tracker::TrackLocalMap(FrameResult* result) {
  const Clock::time_point tm = Clock::now();
  const frontend::ScalePyramid& pyramid = extractor_->pyramid();
  const map::LocalMapSnapshot& snap = *snapshot_;
  ++mark_;
  // Local keyframes: those observing the current matches, by votes, then their best neighbours (ORB-SLAM's
  // UpdateLocalKeyFrames; at most 80).
  local_keyframes_.clear();
  for (std::size_t k = 0; k < current_.point_slot.size(); ++k) {
    const int s = current_.point_slot[k];
    if (s < 0) continue;
    const map::SnapshotPoint& p = snap.points[s];
    for (std::uint32_t o = 0; o < p.observer_count; ++o) {
      const int kf = static_cast<int>(snap.observer_slots[p.observer_begin + o]);
      if (keyframe_votes_[kf]++ == 0) local_keyframes_.push_back(kf);
    }
    point_mark_[s] = mark_;  // matched already: not searched again
    ++visible_[s];
  }
  if (local_keyframes_.empty()) {
    result->timings.matching_ms += MsSince(tm);
    return false;
  }
  std::sort(local_keyframes_.begin(), local_keyframes_.end(), [&](int a, int b) {
    return keyframe_votes_[a] != keyframe_votes_[b] ? keyframe_votes_[a] > keyframe_votes_[b] : a < b;
  });
  reference_kf_ = snap.keyframes[local_keyframes_.front()].id;
  constexpr std::size_t kMaxLocalKeyFrames = 80;
  const std::size_t voted = local_keyframes_.size();
  for (std::size_t i = 0; i < voted && local_keyframes_.size() < kMaxLocalKeyFrames; ++i) {
    int taken = 0;
    for (int neighbour : snap.keyframes[local_keyframes_[i]].covisible) {
      if (taken >= 10 || local_keyframes_.size() >= kMaxLocalKeyFrames) break;
      if (keyframe_votes_[neighbour] != 0) continue;
      keyframe_votes_[neighbour] = -1;  // in the list
      local_keyframes_.push_back(neighbour);
      ++taken;
    }
  }
  for (int kf : local_keyframes_) keyframe_votes_[kf] = 0;

  // Local points in the frustum (ORB-SLAM's isInFrustum): in front, inside the image, within the scale range
  // (with 20 % slack), and seen within 60 degrees of their mean viewing direction.
  const Eigen::Vector3d center = current_.T_c_w.inverse().translation();
  const bool after_recovery = current_.index < last_recovery_frame_ + 2;
  const double th = after_recovery ? 5.0 : 1.0;
  refs_.clear();
  ref_slot_.clear();
  int local_points = 0;
  for (int kf : local_keyframes_) {
    for (int s : snap.keyframes[kf].point_slot) {
      if (s < 0 || point_mark_[s] == mark_) continue;
      point_mark_[s] = mark_;
      ++local_points;
      const map::SnapshotPoint& p = snap.points[s];
      Eigen::Vector3d p_c;
      Eigen::Vector2d uv;
      if (!Project(p.p_w, current_.T_c_w, &p_c, &uv)) continue;
      const Eigen::Vector3d ray = p.p_w - center;
      const double distance = ray.norm();
      if (distance < 0.8 * p.min_distance || distance > 1.2 * p.max_distance) continue;
      const double view_cos = ray.dot(p.normal) / distance;
      if (view_cos < kViewingCosLimit) continue;
      const int level = pyramid.PredictLevel(distance, p.max_distance);
      ++visible_[s];
      matching::ProjectedFeature ref;
      ref.uv = uv;
      ref.radius = (view_cos > 0.998 ? 2.5 : 4.0) * th * pyramid.scale[level];
      ref.min_level = std::max(0, level - 1);
      ref.max_level = level;
      ref.descriptor = p.descriptor.data();
      ref.predicted_level = level;
      refs_.push_back(ref);
      ref_slot_.push_back(s);
    }
  }
  result->local_map_points = local_points;
  matching::ProjectionSearchOptions search;
  search.max_distance = matching::kHighThreshold;
  search.ratio = 0.8;
  search.ratio_only_same_level = true;
  search.check_orientation = false;
  keypoint_to_ref_.assign(current_.features.size(), matching::kNoMatch);
  for (std::size_t k = 0; k < current_.point_slot.size(); ++k) {
    if (current_.point_slot[k] >= 0) keypoint_to_ref_[k] = kMatchedBefore;
  }
  matcher_.SearchByProjection(current_.features, refs_, search, &keypoint_to_ref_);
  ApplyMatches();
  result->timings.matching_ms += MsSince(tm);

  const int inliers = OptimizePose(result);
  for (std::size_t k = 0; k < current_.point_slot.size(); ++k) {
    if (current_.point_slot[k] >= 0) ++found_[current_.point_slot[k]];
  }
  const int needed = current_.index < last_recovery_frame_ + options_.keyframes.max_frames
                         ? std::max(50, options_.local_map_min_inliers)
                         : options_.local_map_min_inliers;
  return inliers >= needed;
}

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
  const Clock::time_point ts = Clock::now();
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
