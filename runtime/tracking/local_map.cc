#include "runtime/tracking/local_map.h"

#include <algorithm>
#include <cmath>

namespace attslam::tracking {

void LocalMap::Resize() {
  const std::size_t n = snapshot_->points.size();
  visible_.assign(n, 0);
  found_.assign(n, 0);
  point_mark_.assign(n, 0);
  keyframe_votes_.assign(snapshot_->keyframes.size(), 0);
}

int LocalMap::SelectKeyFrames(const TrackedFrame& current) {
  const map::LocalMapSnapshot& snap = *snapshot_;
  ++mark_;
  local_keyframes_.clear();
  for (std::size_t k = 0; k < current.point_slot.size(); ++k) {
    const int s = current.point_slot[k];
    if (s < 0) continue;
    const map::SnapshotPoint& p = snap.points[s];
    for (std::uint32_t o = 0; o < p.observer_count; ++o) {
      const int kf = static_cast<int>(snap.observer_slots[p.observer_begin + o]);
      if (keyframe_votes_[kf]++ == 0) local_keyframes_.push_back(kf);
    }
    point_mark_[s] = mark_;  // matched already: not searched again
    ++visible_[s];
  }
  if (local_keyframes_.empty()) return -1;
  std::sort(local_keyframes_.begin(), local_keyframes_.end(), [&](int a, int b) {
    return keyframe_votes_[a] != keyframe_votes_[b] ? keyframe_votes_[a] > keyframe_votes_[b] : a < b;
  });
  const int best = local_keyframes_.front();
  const std::size_t voted = local_keyframes_.size();
  for (std::size_t i = 0; i < voted && local_keyframes_.size() < kMaxKeyFrames; ++i) {
    int taken = 0;
    for (int neighbour : snap.keyframes[local_keyframes_[i]].covisible) {
      if (taken >= kNeighboursPerKeyFrame || local_keyframes_.size() >= kMaxKeyFrames) break;
      if (keyframe_votes_[neighbour] != 0) continue;
      keyframe_votes_[neighbour] = -1;  // in the list
      local_keyframes_.push_back(neighbour);
      ++taken;
    }
  }
  for (int kf : local_keyframes_) keyframe_votes_[kf] = 0;
  return best;
}

int LocalMap::ProjectPoints(const TrackedFrame& current, const FrameProjector& projector,
                            const frontend::ScalePyramid& pyramid, bool after_recovery) {
  const map::LocalMapSnapshot& snap = *snapshot_;
  const Eigen::Vector3d center = current.T_c_w.inverse().translation();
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
      if (!projector.Project(p.p_w, current.T_c_w, &p_c, &uv)) continue;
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
  return local_points;
}

void LocalMap::CountFound(const TrackedFrame& current) {
  for (std::size_t k = 0; k < current.point_slot.size(); ++k) {
    if (current.point_slot[k] >= 0) ++found_[current.point_slot[k]];
  }
}

void LocalMap::TakeVisibility(std::vector<map::PointVisibility>* out) {
  const map::LocalMapSnapshot& snap = *snapshot_;
  for (std::size_t s = 0; s < visible_.size(); ++s) {
    if (visible_[s] == 0 && found_[s] == 0) continue;
    out->push_back({snap.points[s].id, visible_[s], found_[s]});
    visible_[s] = 0;
    found_[s] = 0;
  }
}

}  // namespace attslam::tracking
