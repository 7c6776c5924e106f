// The final pose of a culled keyframe, for the trajectory output.
//
// An erased keyframe leaves the map's optimisation: its last pose is frozen, and so is its pose relative to a
// neighbour (map::KeyFrame::FinalPose). Mapping may correct the map around it long after: after a low-parallax
// initialisation the first seconds of a map are rotated and scaled by bundle adjustment as parallax accumulates
// (measured on the shared renderer's V2_01 seed 3: keyframes culled in that period end 2 to 3 degrees off while
// every surviving keyframe is within 0.15 degrees). The frames tracked against such a keyframe follow it into the
// trajectory, so its pose is solved again at the end: a pose-only optimisation (kernels/ba/pose_optimizer.h, the
// tracking weighting: octave information times the keypoint's saliency weight, Huber, outliers reclassified) of
// the keypoints it observed against where those points are now (following merges), started from the parent-chain
// pose. With fewer than kMinSettlingPoints points left, or inliers, the parent-chain pose stands.
#pragma once

#include <array>
#include <vector>

#include "kernels/ba/pose_optimizer.h"
#include "runtime/core/lie.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/map_types.h"

namespace attslam::mapping {

inline constexpr int kMinSettlingPoints = 30;

class FinalPoseSolver {
 public:
  FinalPoseSolver(const std::array<double, 4>& intrinsics, const frontend::ScalePyramid& pyramid);

  // kf's T_c_w if it is good; else its pose solved against the map as it is now (see above).
  SE3d FinalPose(const map::KeyFrame& kf);

 private:
  std::array<double, 4> intrinsics_;  // fx, fy, cx, cy
  frontend::ScalePyramid pyramid_;
  std::vector<kernels::ba::PoseObservation> observations_;
};

}  // namespace attslam::mapping
