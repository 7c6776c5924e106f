// Pose refinement after each search (ORB-SLAM's Optimizer::PoseOptimization as Tracking calls it): the frame's
// matches become observations of fixed map points, kernels/ba's pose-only optimiser refines T_c_w from the
// frame's pose guess, and the matches it classifies as outliers are dropped (ORB-SLAM discards them after each
// pose optimisation).
//
// Observation of keypoint k matched to snapshot point s:
//   p_w = the point, uv = k's undistorted pixel, information = 1 / sigma^2 = s^(-2 level(k)) of the pyramid,
//   weight = weights[k], the keypoint's weight (1 in the ORB-SLAM baseline; a saliency weight once a saliency
//   source fills TrackedFrame::weights: the seam of Attention-SLAM's weighted tracking).
// With fewer than 3 observations nothing is solved, the pose and matches stay and the result is 0 inliers. A
// solver error (it reports only invalid inputs, which tracking does not produce) is treated the same way.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "kernels/ba/pose_optimizer.h"
#include "runtime/core/camera.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/tracking/tracked_frame.h"

namespace attslam::tracking {

class PoseRefiner {
 public:
  PoseRefiner(const kernels::ba::PoseOptimizerOptions& options, const Camera& camera);

  // Refines frame->T_c_w against its matches (point_slot into `snapshot`); weights: one per keypoint. Returns
  // the inliers; outliers get point_slot -1.
  int Refine(const map::LocalMapSnapshot& snapshot, const frontend::ScalePyramid& pyramid,
             std::span<const float> weights, TrackedFrame* frame);

  // The optimiser's result of the last solve (its covariance feeds the keyframe decision); kept across calls
  // and frames that solve nothing.
  const kernels::ba::PoseOptimizerResult& last_result() const { return last_result_; }
  // The observations of the last Refine as it handed them to the optimiser (point, pixel, information, weight;
  // the outlier flags as the optimiser left them when it ran), observation o being of keypoint
  // last_keypoints()[o]. Read-only: what tests check the optimiser received.
  std::span<const kernels::ba::PoseObservation> last_observations() const { return observations_; }
  std::span<const int> last_keypoints() const { return keypoints_; }

 private:
  kernels::ba::PoseOptimizerOptions options_;
  std::array<double, 4> intrinsics_;  // fx, fy, cx, cy
  std::vector<kernels::ba::PoseObservation> observations_;
  std::vector<int> keypoints_;  // keypoint of observations_[o]
  kernels::ba::PoseOptimizerResult last_result_;
};

}  // namespace attslam::tracking
