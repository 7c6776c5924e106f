#include "runtime/tracking/snapshot_matcher.h"

#include <algorithm>

namespace attslam::tracking {

SnapshotMatcher::SnapshotMatcher(kernels::orb::HammingKernels hamming, const FrameProjector& projector)
    : matcher_(hamming), projector_(projector) {}

int SnapshotMatcher::Search(std::span<const matching::ProjectedFeature> refs, std::span<const int> slots,
                            const matching::ProjectionSearchOptions& options, TrackedFrame* current) {
  matcher_.SearchByProjection(current->features, refs, options, &keypoint_to_ref_);
  int n = 0;
  for (std::size_t k = 0; k < keypoint_to_ref_.size(); ++k) {
    const int r = keypoint_to_ref_[k];
    if (r < 0 || current->point_slot[k] >= 0) continue;
    current->point_slot[k] = slots[r];
    current->outlier[k] = 0;
    ++n;
  }
  return n;
}

int SnapshotMatcher::MatchLastFrame(const TrackedFrame& last, const map::LocalMapSnapshot& snapshot,
                                    const frontend::ScalePyramid& pyramid, double radius, int min_matches,
                                    TrackedFrame* current) {
  matching::ProjectionSearchOptions search;
  search.max_distance = matching::kHighThreshold;
  search.ratio = 1.0;  // ORB-SLAM has no ratio test against the last frame: the window is small
  search.ratio_only_same_level = false;
  search.check_orientation = true;
  int matches = 0;
  for (int attempt = 1; attempt <= 2 && matches < min_matches; ++attempt) {
    current->ClearMatches();
    refs_.clear();
    ref_slot_.clear();
    const double window = radius * attempt;
    for (std::size_t i = 0; i < last.point_slot.size(); ++i) {
      const int s = last.point_slot[i];
      if (s < 0 || last.outlier[i]) continue;
      const map::SnapshotPoint& point = snapshot.points[s];
      Eigen::Vector3d p_c;
      Eigen::Vector2d uv;
      if (!projector_.Project(point.p_w, current->T_c_w, &p_c, &uv)) continue;
      const kernels::orb::Keypoint& kp = last.features.keypoints[i];
      matching::ProjectedFeature ref;
      ref.uv = uv;
      ref.radius = window * pyramid.scale[kp.level];
      ref.min_level = std::max(0, kp.level - 1);
      ref.max_level = kp.level + 1;
      ref.descriptor = point.descriptor.data();
      ref.angle = kp.angle;
      refs_.push_back(ref);
      ref_slot_.push_back(s);
    }
    keypoint_to_ref_.assign(current->features.size(), matching::kNoMatch);
    matches = Search(refs_, ref_slot_, search, current);
  }
  return matches;
}

int SnapshotMatcher::MatchKeyFrame(const map::SnapshotKeyFrame& keyframe, const map::LocalMapSnapshot& snapshot,
                                   double radius, TrackedFrame* current) {
  current->ClearMatches();
  refs_.clear();
  ref_slot_.clear();
  const frontend::FrameFeatures& features = keyframe.data->features;
  for (std::size_t i = 0; i < keyframe.point_slot.size(); ++i) {
    const int s = keyframe.point_slot[i];
    if (s < 0) continue;
    Eigen::Vector3d p_c;
    Eigen::Vector2d uv;
    if (!projector_.Project(snapshot.points[s].p_w, current->T_c_w, &p_c, &uv)) continue;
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
  matching::ProjectionSearchOptions search;
  search.max_distance = matching::kLowThreshold;
  search.ratio = 0.7;
  search.ratio_only_same_level = false;
  search.check_orientation = true;
  keypoint_to_ref_.assign(current->features.size(), matching::kNoMatch);
  return Search(refs_, ref_slot_, search, current);
}

int SnapshotMatcher::MatchMore(std::span<const matching::ProjectedFeature> refs, std::span<const int> slots,
                               TrackedFrame* current) {
  matching::ProjectionSearchOptions search;
  search.max_distance = matching::kHighThreshold;
  search.ratio = 0.8;
  search.ratio_only_same_level = true;
  search.check_orientation = false;
  keypoint_to_ref_.assign(current->features.size(), matching::kNoMatch);
  for (std::size_t k = 0; k < current->point_slot.size(); ++k) {
    if (current->point_slot[k] >= 0) keypoint_to_ref_[k] = kMatchedBefore;
  }
  return Search(refs, slots, search, current);
}

}  // namespace attslam::tracking
