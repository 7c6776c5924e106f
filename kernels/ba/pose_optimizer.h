// Pose-only optimisation for tracking: the 6x6 problem of one pinhole camera against fixed map points, with the
// weighting of the full BA (information 1/sigma^2 of the octave times the saliency weight, Huber as IRLS) and
// ORB-SLAM's schedule: `rounds` rounds of up to `iterations_per_round` LM iterations, each from the initial pose;
// after each round every observation is reclassified on its unweighted chi^2 (so outliers can come back); the
// robust kernel is used in the first `robust_rounds` rounds only.
//
// Perturbation: T_c_w <- Exp(delta) T_c_w, delta = (upsilon, omega) (kernels/ba/problem.h). The returned Hessian
// H = J' W J of the inliers at the returned pose and its inverse, the covariance, live in that tangent space;
// the entropy keyframe criterion uses 0.5 m (1 + ln 2 pi) + 0.5 log_det_covariance.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "kernels/ba/problem.h"
#include "kernels/common/status.h"

namespace attslam::kernels::ba {

struct PoseObservation {
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  // fixed map point
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();   // undistorted keypoint, pixels
  double information = 1.0;                       // 1 / sigma^2 of the octave
  double weight = 1.0;                            // saliency weight
  bool outlier = false;                           // in: initial classification; out: final classification
};

struct PoseOptimizerOptions {
  int rounds = 4;
  int iterations_per_round = 10;
  double chi2_threshold = 5.991;     // 2 DoF, 95 %
  double huber_delta = 2.447651936;  // sqrt(5.991); <= 0: none
  int robust_rounds = 3;             // ORB-SLAM drops the kernel for the last round
  int min_inliers = 10;              // stop after a round that leaves fewer (ORB-SLAM)
  // LM as in SolverOptions (Ceres's strategy and tolerances).
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  double initial_trust_region_radius = 1e4;
  double min_lm_diagonal = 1e-6;
  double max_lm_diagonal = 1e32;
  Status Validate() const;
};

using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct PoseOptimizerResult {
  int rounds_run = 0;
  int iterations = 0;  // LM trial steps over all rounds
  int num_inliers = 0;
  int num_outliers = 0;
  double initial_cost = 0.0;  // of the first round, at the initial pose (with the kernel)
  double final_cost = 0.0;    // of the last round, at the returned pose (with that round's kernel)
  Matrix6 hessian = Matrix6::Zero();
  Matrix6 covariance = Matrix6::Zero();
  double log_det_covariance = 0.0;
  bool covariance_valid = false;  // false when H is not positive definite (e.g. fewer than 3 inliers)
  std::string message;            // why the covariance is invalid / the schedule stopped early
};

// Optimises camera->q_c_w / t_c_w (its intrinsics (fx, fy, cx, cy) stay) against `observations`, whose outlier
// flags are rewritten. Errors: invalid options, intrinsics or observations (named), no observation at all.
Result<PoseOptimizerResult> OptimizePose(const PoseOptimizerOptions& options, Camera* camera,
                                         std::vector<PoseObservation>* observations);

}  // namespace attslam::kernels::ba
