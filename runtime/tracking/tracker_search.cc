// Tracker: the searches and pose optimisation of one frame against the snapshot (motion model, reference
// keyframe, local map), see tracker.h.
#include "runtime/tracking/tracker.h"

#include <algorithm>
#include <cmath>

#include "runtime/core/stopwatch.h"

namespace attslam::tracking {

namespace {

constexpr double kViewingCosLimit = 0.5;  // ORB-SLAM's isInFrustum: at most 60 degrees from the mean view

}  // namespace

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
  const SteadyClock::time_point tm = SteadyClock::now();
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
  const SteadyClock::time_point tm = SteadyClock::now();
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

int Tracker::OptimizePose(FrameResult* result) {
  const SteadyClock::time_point tp = SteadyClock::now();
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
  const SteadyClock::time_point tm = SteadyClock::now();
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

}  // namespace attslam::tracking
