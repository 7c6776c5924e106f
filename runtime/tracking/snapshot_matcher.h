// The projection searches of tracking against the local map snapshot (ORB-SLAM's ORBmatcher::SearchByProjection
// as Tracking calls it), each matching snapshot points to the keypoints of the frame being tracked:
//
//   MatchLastFrame  motion model (TrackWithMotionModel): the last frame's inlier points, projected with the
//                   motion model's guess, searched within r scale(l) px at levels l-1 .. l+1 of the last frame's
//                   keypoint (level l), distance <= TH_HIGH, no ratio test, orientation check. Fewer than
//                   min_matches: once more with the window doubled (ORB-SLAM mono: r = 15, then 30).
//   MatchKeyFrame   reference keyframe (TrackReferenceKeyFrame): the keyframe's points, projected with the pose
//                   guess, within a fixed window at levels l-2 .. l+2, distance <= TH_LOW, ratio 0.7, orientation
//                   check. ORB-SLAM matches by bag of words here, without any position prior; the window stands
//                   in for it until place recognition arrives.
//   MatchMore       local map (SearchLocalPoints): features the caller predicted (LocalMap::ProjectPoints), for
//                   keypoints not matched yet, distance <= TH_HIGH, ratio 0.8 when the two best are at the same
//                   level, no orientation check.
// The first two replace the frame's matches, the third adds to them. All read the pose guess from
// current->T_c_w and leave it unchanged; a match sets point_slot (and clears outlier) of the keypoint.
#pragma once

#include <span>
#include <vector>

#include "kernels/orb/hamming.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/matching/matcher.h"
#include "runtime/tracking/frame_projector.h"
#include "runtime/tracking/tracked_frame.h"

namespace attslam::tracking {

class SnapshotMatcher {
 public:
  SnapshotMatcher(kernels::orb::HammingKernels hamming, const FrameProjector& projector);

  // Returns the number of matches of the last attempt.
  int MatchLastFrame(const TrackedFrame& last, const map::LocalMapSnapshot& snapshot,
                     const frontend::ScalePyramid& pyramid, double radius, int min_matches, TrackedFrame* current);
  int MatchKeyFrame(const map::SnapshotKeyFrame& keyframe, const map::LocalMapSnapshot& snapshot, double radius,
                    TrackedFrame* current);
  // refs[r] predicts the point of snapshot slot slots[r]. Returns the number of new matches.
  int MatchMore(std::span<const matching::ProjectedFeature> refs, std::span<const int> slots, TrackedFrame* current);

  const FrameProjector& projector() const { return projector_; }

 private:
  // keypoint_to_ref_ marker of keypoints matched by an earlier search (any value other than kNoMatch).
  static constexpr int kMatchedBefore = -2;

  // Searches refs for current's keypoints whose keypoint_to_ref_ is kNoMatch, then moves the new matches into
  // current->point_slot; returns how many.
  int Search(std::span<const matching::ProjectedFeature> refs, std::span<const int> slots,
             const matching::ProjectionSearchOptions& options, TrackedFrame* current);

  matching::Matcher matcher_;
  FrameProjector projector_;
  std::vector<matching::ProjectedFeature> refs_;
  std::vector<int> ref_slot_;  // snapshot point slot of refs_[r]
  std::vector<int> keypoint_to_ref_;
};

}  // namespace attslam::tracking
