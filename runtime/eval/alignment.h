// Least-squares similarity between two point sets (Umeyama 1991, "Least-squares estimation of transformation
// parameters between two point patterns", IEEE PAMI 13(4)), and the trajectory alignment built on it.
//
// Given source points x_i and destination points y_i (i = 1..n), find s, R, t minimising
//   (1/n) sum_i || y_i - (s R x_i + t) ||^2.
// With mu_x, mu_y the means, sigma_x^2 = (1/n) sum ||x_i - mu_x||^2 and Sigma = (1/n) sum (y_i - mu_y)(x_i - mu_x)^T
// = U D V^T (singular values d1 >= d2 >= d3):
//   S = diag(1, 1, det(U) det(V))     (reflection correction: R stays a rotation when the best orthogonal
//                                      matrix U V^T would be a reflection, e.g. for noisy planar points)
//   R = U S V^T,  s = tr(D S) / sigma_x^2  (1 for a rigid fit),  t = mu_y - s R mu_x.
// The solution is unique when rank(Sigma) >= 2; points on a line (or one point) leave a rotation free and are
// reported as Numerical.
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "kernels/common/status.h"
#include "runtime/core/lie.h"
#include "runtime/core/trajectory.h"
#include "runtime/eval/association.h"

namespace attslam::eval {

enum class Alignment {
  kNone,  // compare as given
  kSe3,   // rotation + translation (a stereo / VIO estimate: metric scale)
  kSim3,  // rotation + translation + scale (a monocular estimate: scale unobservable)
};
std::string_view AlignmentName(Alignment alignment);  // "none", "se3", "sim3"
Result<Alignment> ParseAlignment(std::string_view name);

// S_dst_src with dst ~ S * src (columns are points). Needs n >= 3 and the same n in both; errors are
// InvalidArgument (too few or mismatched points) or Numerical (degenerate: collinear or coincident points).
Result<Sim3d> UmeyamaAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale);

struct AlignmentResult {
  Alignment alignment = Alignment::kNone;
  Sim3d S_gt_est;    // maps the estimate's world into the ground truth's: T_gt_w_x ~ S_gt_est * T_est_w_x
  double scale = 1;  // S_gt_est.scale(): the fitted scale for sim3, 1 otherwise
};

// Aligns the estimate's positions of the associated pairs onto the ground truth's. kNone gives the identity;
// se3 / sim3 need at least 3 pairs (InvalidArgument otherwise, naming the count).
Result<AlignmentResult> AlignTrajectories(const Trajectory& gt, const Trajectory& est, const Association& assoc,
                                          Alignment alignment);

}  // namespace attslam::eval
