// What the two halves of the two-view initialiser share (two_view.cc: model estimation, RANSAC and the model
// choice; two_view_reconstruction.cc: ORB-SLAM's ReconstructH / ReconstructF, motion hypotheses checked by
// triangulation). Internal to runtime/geometry: not part of its interface.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "runtime/geometry/two_view.h"

namespace attslam::geometry::two_view_internal {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// 95% quantiles of chi^2: 1 dof for a point-to-line distance (F), 2 dof for a point-to-point transfer (H).
constexpr double kChi2Dof1 = 3.841;
constexpr double kChi2Dof2 = 5.991;
// Rays meeting at less than acos(0.99998) ~ 0.36 deg leave the depth (even its sign) undetermined: such points
// skip the cheirality test and count as good, but are not flagged triangulated (ORB-SLAM's CheckRT).
constexpr double kCosParallaxAtInfinity = 0.99998;
constexpr std::size_t kParallaxRank = kTwoViewParallaxRank;
constexpr int kSampleSize = 8;

using Sample = std::array<int, kSampleSize>;  // indices into the matches

std::string Num(double v);

// Matched pixels in match order: x1[i] = kp1[matches[i].i1], x2[i] = kp2[matches[i].i2].
struct Correspondences {
  std::vector<Vector2d> x1, x2;
  int size() const { return static_cast<int>(x1.size()); }
};

struct ModelFit {
  Matrix3d M21 = Matrix3d::Zero();  // H21 or F21, in pixels
  double score = 0.0;
  std::vector<char> inliers;
};

// The result of triangulating the model's inliers under one (R21, t21) hypothesis (ORB-SLAM's CheckRT).
struct RtCheck {
  int num_good = 0;  // inliers in front of both cameras (or at infinity) reprojecting within th2 in both images
  double parallax_deg = 0.0;
  std::vector<Vector3d> points;    // camera-1 frame, set where good
  std::vector<char> triangulated;  // good and with parallax
};

struct Motion {
  Matrix3d R21;
  Vector3d t21;  // unit norm
};

struct Reconstruction {
  bool ok = false;
  TwoViewFailure failure = TwoViewFailure::kNone;
  std::string message;
  Motion motion{Matrix3d::Identity(), Vector3d::Zero()};
  RtCheck check;
};

int CountInliers(const std::vector<char>& inliers);

// ORB-SLAM's ReconstructH / ReconstructF: the motion hypotheses of the model, each checked by triangulating its
// inliers; ok when the best is clearly better than the second and has enough parallax and good points.
Reconstruction ReconstructHomography(const ModelFit& fit, const Eigen::Matrix3d& K, const Correspondences& c,
                                     const TwoViewOptions& options);
Reconstruction ReconstructFundamental(const ModelFit& fit, const Eigen::Matrix3d& K, const Correspondences& c,
                                      const TwoViewOptions& options);

}  // namespace attslam::geometry::two_view_internal
