#include "runtime/mapping/final_poses.h"

namespace attslam::mapping {

FinalPoseSolver::FinalPoseSolver(const std::array<double, 4>& intrinsics, const frontend::ScalePyramid& pyramid)
    : intrinsics_(intrinsics), pyramid_(pyramid) {}

SE3d FinalPoseSolver::FinalPose(const map::KeyFrame& kf) {
  const SE3d chain = kf.FinalPose();
  if (!kf.bad) return chain;
  observations_.clear();
  for (const auto& [i, point] : kf.points_at_erase) {
    const map::MapPoint* p = point;
    while (p->bad && p->replaced_by != nullptr) p = p->replaced_by;  // merged: the point it lives on as
    if (p->bad) continue;
    const auto k = static_cast<std::size_t>(i);
    kernels::ba::PoseObservation obs;
    obs.p_w = p->p_w;
    obs.uv = kf.data->features.undistorted[k];
    obs.information = pyramid_.inv_sigma2[static_cast<std::size_t>(kf.data->features.level(k))];
    obs.weight = k < kf.data->weights.size() ? kf.data->weights[k] : 1.0f;
    observations_.push_back(obs);
  }
  if (static_cast<int>(observations_.size()) < kMinSettlingPoints) return chain;
  kernels::ba::Camera camera;
  camera.q_c_w = chain.unit_quaternion();
  camera.t_c_w = chain.translation();
  camera.intrinsics = intrinsics_;
  const Result<kernels::ba::PoseOptimizerResult> solved =
      kernels::ba::OptimizePose(kernels::ba::PoseOptimizerOptions{}, &camera, &observations_);
  if (!solved.ok() || solved->num_inliers < kMinSettlingPoints) return chain;
  return SE3d(camera.q_c_w, camera.t_c_w);
}

}  // namespace attslam::mapping
