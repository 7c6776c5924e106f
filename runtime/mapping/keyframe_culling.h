// Keyframe culling, ORB-SLAM's KeyFrameCulling: a keyframe whose points are nearly all seen as well by other
// keyframes adds nothing to the map but cost, and is erased.
#pragma once

#include "runtime/map/map_types.h"

namespace attslam::mapping {

inline constexpr int kRedundancyMinObservers = 3;

// The points of `candidate` and how many of them are redundant: a good point with more than 3 observations that
// at least 3 other keyframes see at the same, a finer, or the next coarser octave (level_other <= level + 1,
// ORB-SLAM's test).
struct Redundancy {
  int points = 0;
  int redundant = 0;
};
Redundancy CountRedundantPoints(const map::KeyFrame& candidate);

// Erases each covisible keyframe of kf (all of kf->ordered, in order; not kf, not the gauge, not bad) with
// redundant > redundancy_ratio * points (points > 0). Returns the number erased.
int CullRedundantKeyFrames(map::KeyFrame* kf, double redundancy_ratio, map::Map* map);

}  // namespace attslam::mapping
