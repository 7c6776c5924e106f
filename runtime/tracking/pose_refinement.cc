#include "runtime/tracking/pose_refinement.h"

#include <utility>

#include "kernels/common/status.h"

namespace attslam::tracking {

PoseRefiner::PoseRefiner(const kernels::ba::PoseOptimizerOptions& options, const Camera& camera)
    : options_(options), intrinsics_{camera.fx(), camera.fy(), camera.cx(), camera.cy()} {}

int PoseRefiner::Refine(const map::LocalMapSnapshot& snapshot, const frontend::ScalePyramid& pyramid,
                        std::span<const float> weights, TrackedFrame* frame) {
  ATTSLAM_CHECK(weights.size() == frame->point_slot.size());
  observations_.clear();
  keypoints_.clear();
  for (std::size_t k = 0; k < frame->point_slot.size(); ++k) {
    const int s = frame->point_slot[k];
    if (s < 0) continue;
    kernels::ba::PoseObservation obs;
    obs.p_w = snapshot.points[s].p_w;
    obs.uv = frame->features.undistorted[k];
    obs.information = pyramid.inv_sigma2[frame->features.level(k)];
    obs.weight = weights[k];
    observations_.push_back(obs);
    keypoints_.push_back(static_cast<int>(k));
  }
  if (observations_.size() < 3) return 0;
  kernels::ba::Camera camera;
  camera.q_c_w = frame->T_c_w.unit_quaternion();
  camera.t_c_w = frame->T_c_w.translation();
  camera.intrinsics = intrinsics_;
  Result<kernels::ba::PoseOptimizerResult> solved = kernels::ba::OptimizePose(options_, &camera, &observations_);
  if (!solved.ok()) return 0;
  frame->T_c_w = SE3d(camera.q_c_w, camera.t_c_w);
  last_result_ = std::move(*solved);
  int inliers = 0;
  for (std::size_t o = 0; o < observations_.size(); ++o) {
    if (observations_[o].outlier) {
      frame->point_slot[keypoints_[o]] = -1;
    } else {
      ++inliers;
    }
  }
  return inliers;
}

}  // namespace attslam::tracking
