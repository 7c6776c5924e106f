// A bundle-adjustment problem as plain structs: cameras, points, observations. No OpenCV, no map types.
//
// Residual of observation i of point X (world) in camera c with pose T_c_w = (R, t):
//   p = R X + t                                     (the point in camera coordinates)
//   kPinhole:  r = (fx p.x / p.z + cx, fy p.y / p.z + cy) - uv            (undistorted keypoints; 2x3x6 blocks)
//   kBal:      q = -p.xy / p.z,  r = f (1 + k1 |q|^2 + k2 |q|^4) q - uv  (Snavely; the camera looks down -z;
//              2x3x9 blocks: the camera block is the pose plus f, k1, k2, as Ceres optimises it on BAL problems)
//
// Cost (Ceres convention, 0.5 in front):
//   s_i   = w_i * info_i * |r_i|^2        info = 1/sigma^2 of the keypoint's pyramid octave, w = saliency weight
//   cost  = 0.5 * sum_i rho(s_i)          rho = Huber on s with threshold delta^2 (or rho(s) = s without a kernel)
// The robust kernel is applied as iteratively reweighted least squares: each linearisation weighs observation i by
// rho'(s_i) w_i info_i. Outliers are classified on the UNWEIGHTED chi^2 e_i = info_i |r_i|^2 (5.991 for 2 DoF),
// so that a down-weighted observation in a low-saliency region is still rejected when it is wrong.
//
// Parameters and their updates (state once, used everywhere in kernels/ba):
//   pose          left perturbation T_c_w <- Exp(delta) * T_c_w, delta = (upsilon, omega) (runtime/core/lie.h)
//                 [kBal: rotation multiplicative on the left, R <- Exp(omega) R, translation additive, t <- t + upsilon
//                  -- Ceres's BAL parametrisation except that the rotation moves on SO(3) instead of adding to the
//                  angle-axis vector]
//   intrinsics    kBal only: f, k1, k2 additive (camera tangent = (upsilon, omega, df, dk1, dk2), 9 entries)
//   point         additive, X <- X + dX
// Fixed cameras (the gauge, and the outer keyframes of a local window) and fixed points are constants.
// Every free point is marginalised (eliminated by the Schur complement); there is no other kind of free point.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "kernels/common/status.h"

namespace attslam::kernels::ba {

enum class CameraModel {
  kPinhole,  // fixed intrinsics (fx, fy, cx, cy), pose block of 6
  kBal,      // Snavely camera: pose + (f, k1, k2), block of 9
};

// Number of parameters of one camera block in the tangent space.
constexpr int CameraBlockSize(CameraModel model) {
  return model == CameraModel::kPinhole ? 6 : 9;
}

struct Camera {
  Eigen::Quaterniond q_c_w = Eigen::Quaterniond::Identity();  // R_c_w
  Eigen::Vector3d t_c_w = Eigen::Vector3d::Zero();
  // kPinhole: (fx, fy, cx, cy), constant.  kBal: (f, k1, k2, unused), optimised unless the camera is fixed.
  std::array<double, 4> intrinsics{1.0, 1.0, 0.0, 0.0};
  bool fixed = false;
};

struct Point {
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  bool fixed = false;
};

struct Observation {
  int camera = -1;
  int point = -1;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // pixels (BAL: origin at the image centre, y up)
  double information = 1.0;                      // 1 / sigma^2 of the octave the keypoint was detected in (> 0)
  double weight = 1.0;                           // saliency weight w >= 0; multiplies the information
  bool outlier = false;                          // excluded from the cost; ClassifyOutliers sets it
};

struct Problem {
  CameraModel model = CameraModel::kPinhole;
  std::vector<Camera> cameras;
  std::vector<Point> points;
  std::vector<Observation> observations;
};

// Checks indices, finiteness, information > 0, weight >= 0, intrinsics and that something is free to move;
// the message names the element ("observation 17: camera index 60 out of range [0, 49)").
Status ValidateProblem(const Problem& problem);

}  // namespace attslam::kernels::ba
