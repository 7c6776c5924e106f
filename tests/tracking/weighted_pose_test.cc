// Attention-SLAM's weights reach the pose-only optimisation (issue 14's acceptance, tracking part): a cluster of
// wrong matches in a region of saliency 0 pulls the unweighted pose by a closed-form amount, and the weighted one
// by the same closed form with the weights w = (p + b) / 255 of saliency::KeypointWeights, which the test reads
// back from the observations PoseRefiner handed to the optimiser.
//
// Geometry, in the camera frame of the true pose T, pixels relative to the principal point: 16 points on the plane
// z = Z = 5 m, each at |u - cx| = 100 px, the set symmetric under u -> -u and under v -> -v:
//   W, the cluster: 4 points at (+-100, +-45) px, matched d = 2 px off in u (keypoint and undistorted pixel);
//   C, the rest:   12 points at (+-100, +-110 | +-160 | +-210) px, observed exactly.
// The saliency map is 0 over the box |u - cx| <= 140, |v - cy| <= 80 (all of W, none of C) and 255 elsewhere.
//
// Claim: the optimum is T* = Exp(tau e_x) T, a pure translation along the camera's x, with
//   a := fx tau / Z = (sum_i w_i d_i) / (sum_i w_i)      (d_i = d on W, 0 on C; the weighted mean pixel shift).
// Proof: at T* point i is (X_i + tau, Y_i, Z) in the camera, so u_i = fx (X_i + tau) / Z + cx exactly and v_i is
// unchanged: r_u,i = a - d_i, r_v,i = 0. With rho_i = w_i (a - d_i) and (x_i, y_i) = (X_i + tau, Y_i) / Z, the
// cost's gradient along the left perturbation dp = upsilon + omega x p (rows du = fx (dX / Z - X dZ / Z^2)) is
//   t_x: fx / Z sum rho_i    t_y: 0    t_z: -fx / Z sum rho_i x_i
//   w_x: -fx sum rho_i x_i y_i    w_y: fx sum rho_i (1 + x_i^2)    w_z: -fx sum rho_i y_i.
// The choice of a makes sum rho_i = 0 (this is the formula above). The weights are constant on W and on C and both
// sets are symmetric, so sum rho_i y_i = sum rho_i x_i y_i = 0, and with x_i = x0_i + tau / Z, x0_i = +-m:
//   sum rho_i x_i = sum rho_i x0_i + (tau / Z) sum rho_i = 0,
//   sum rho_i x_i^2 = m^2 sum rho_i + 2 (tau / Z) sum rho_i x0_i + (tau / Z)^2 sum rho_i = 0.
// So the gradient vanishes at T*: the closed form is exact for the nonlinear cost, not a linearisation. (Equal
// |u - cx| for every point is what lets the cluster excite t_x alone; a cluster off the centre of mass of the
// others would also tilt the pose, and the amount would stop being a one-line formula.)
//
// Options: the tracker's robust schedule (PoseOptimizerOptions{}: Huber, 4 outlier rounds from the guess, the
// last without the kernel, chi^2 5.991). At T* every residual is under the Huber threshold in s = w info |r|^2 (at
// most 1.5^2 = 2.25 unweighted, 1.98^2 * 8 / 255 on the weighted cluster, < 5.991) and every unweighted chi^2 is
// below 5.991 (at most 1.98^2 = 3.92), so the kernel is quadratic at the optimum and every round keeps all 16
// observations and converges to the same T*. For the exact comparison the LM stopping tolerances are set to 0
// with 100 trials per round, so that LM runs to round-off: with the tracker's function_tolerance (1e-6 of the
// cost) it stops ~1 % of tau short along the plane's weak direction (t_x against w_y: at one depth and |x| = m
// their u rows are proportional, fx / Z against fx (1 + m^2), only the v rows' fy x y tell them apart, and with a
// non-zero residual at the optimum LM converges only linearly there). The last test runs the tracker's options
// unchanged.
//
// The numbers, b = 8 (small: a zero-saliency keypoint keeps 8 / 255 = 3 % of its weight):
//   unweighted (the baseline, w = 1):  a = 4 * 2 / 16 = 0.5 px,                      tau = 5 * 0.5 / 458 m = 5.459 mm
//   weighted (w_W = 8/255, w_C = 263/255): a = 4 * 8 * 2 / (12 * 263 + 4 * 8) = 64 / 3188 px, tau = 0.219 mm,
// 24.9 times closer to the true pose.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>

#include "runtime/saliency/keypoint_weights.h"
#include "runtime/tracking/pose_refinement.h"
#include "tests/tracking/tracking_test_util.h"

namespace attslam::tracking {
namespace {

using namespace test_util;  // NOLINT(build/namespaces)

constexpr double kDepth = 5.0, kHalfWidth = 100.0, kOffset = 2.0, kFloor = 8.0;
constexpr int kCluster = 4, kCorrect = 12, kPoints = kCluster + kCorrect;

// The true pose: a camera at (0.3, -0.1, 0.2) turned by (2, -3, 1) degrees (any pose: the geometry is stated in
// its camera frame).
SE3d TruePose() {
  const SE3d T_w_c(ExpSO3(Eigen::Vector3d(2.0, -3.0, 1.0) * (std::numbers::pi / 180.0)),
                   Eigen::Vector3d(0.3, -0.1, 0.2));
  return T_w_c.inverse();
}

// Pixels relative to the principal point: the cluster first (keypoints 0 .. 3), then the correct points.
std::vector<Eigen::Vector2d> Offsets() {
  std::vector<Eigen::Vector2d> o;
  for (double sy : {-1.0, 1.0})
    for (double sx : {-1.0, 1.0}) o.emplace_back(sx * kHalfWidth, sy * 45.0);
  for (double dv : {110.0, 160.0, 210.0})
    for (double sy : {-1.0, 1.0})
      for (double sx : {-1.0, 1.0}) o.emplace_back(sx * kHalfWidth, sy * dv);
  return o;
}

// 0 over |u - cx| <= 140, |v - cy| <= 80; 255 elsewhere.
cv::Mat SaliencyMap() {
  cv::Mat map(480, 752, CV_8UC1, cv::Scalar(255));
  const int x0 = static_cast<int>(kCx) - 140, y0 = static_cast<int>(kCy) - 80;
  map(cv::Rect(x0, y0, 281, 161)).setTo(cv::Scalar(0));
  return map;
}

struct Scene {
  std::shared_ptr<const map::LocalMapSnapshot> snap;
  TrackedFrame frame;
};

// Keypoint k observes point k; the cluster's keypoints sit d px right of their points' projections. The frame's
// pose is the guess: the true pose moved by 5 cm and 1 degree.
Scene MakeScene() {
  Scene s;
  SnapshotBuilder b;
  const SE3d T = TruePose();
  const std::vector<Eigen::Vector2d> offsets = Offsets();
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector2d uv(kCx + offsets[k].x(), kCy + offsets[k].y());
    const Eigen::Vector3d p_c((uv.x() - kCx) / kFx * kDepth, (uv.y() - kCy) / kFy * kDepth, kDepth);
    b.AddPoint(k, T.inverse() * p_c);
    AddKeypoint(&s.frame, uv + Eigen::Vector2d(k < kCluster ? kOffset : 0.0, 0.0), Descriptor{});
  }
  Finish(&s.frame);
  for (int k = 0; k < kPoints; ++k) s.frame.point_slot[k] = k;
  s.frame.T_c_w = SE3d(ExpSO3(Eigen::Vector3d(0.01, -0.015, 0.005)), Eigen::Vector3d(0.03, 0.04, -0.02)) * T;
  s.snap = b.Build();
  return s;
}

// The weights as TrackedFrame stores them, in float: 8 / 255 and 263 / 255 rounded to float (the prediction uses
// the rounded values, 6e-8 relative away from the exact fractions).
const double kClusterWeight = static_cast<float>(kFloor / 255.0);
const double kCorrectWeight = static_cast<float>((255.0 + kFloor) / 255.0);

// tau of the closed form: Z / fx times the weighted mean shift.
double PredictedTau(double w_cluster, double w_correct) {
  const double a = kCluster * w_cluster * kOffset / (kCluster * w_cluster + kCorrect * w_correct);
  return kDepth * a / kFx;
}

struct Solved {
  SE3d T_c_w;
  std::vector<kernels::ba::PoseObservation> observations;  // as the optimiser received them
  std::vector<int> keypoints;
  int inliers = 0;
};

// The tracker's options with LM run to round-off (see the top).
kernels::ba::PoseOptimizerOptions ToRoundOff() {
  kernels::ba::PoseOptimizerOptions o;
  o.function_tolerance = o.gradient_tolerance = o.parameter_tolerance = 0.0;
  o.iterations_per_round = 100;
  return o;
}

Solved Refine(Scene s, const kernels::ba::PoseOptimizerOptions& options = ToRoundOff()) {
  PoseRefiner r(options, TestCamera());
  Solved out;
  out.inliers = r.Refine(*s.snap, TestPyramid(), s.frame.weights, &s.frame);
  out.T_c_w = s.frame.T_c_w;
  out.observations.assign(r.last_observations().begin(), r.last_observations().end());
  out.keypoints.assign(r.last_keypoints().begin(), r.last_keypoints().end());
  return out;
}

// The solved pose against the prediction T* = Exp(tau e_x) T: D = T_solved T^-1 is a pure translation
// (tau, 0, 0) in the camera frame. The closed form is exact and LM runs to round-off, so the tolerance is
// round-off of a scene 5 m deep: 1e-11 m, and 1e-11 m / 5 m of rotation (1e-9 of tau_weighted is 2e-13 m).
void ExpectPureTranslation(const SE3d& T_c_w, double tau) {
  const SE3d D = T_c_w * TruePose().inverse();
  EXPECT_NEAR(D.translation().x(), tau, 1e-11);
  EXPECT_NEAR(D.translation().y(), 0.0, 1e-11);
  EXPECT_NEAR(D.translation().z(), 0.0, 1e-11);
  EXPECT_LT(LogSO3(D.unit_quaternion()).norm(), 1e-11 / kDepth);
}

TEST(WeightedPose, TheClusterPullsTheUnweightedPoseByTheMeanShift) {
  Scene s = MakeScene();  // weights 1: the ORB-SLAM baseline
  const Solved u = Refine(s);
  EXPECT_EQ(u.inliers, kPoints);
  const double tau = PredictedTau(1.0, 1.0);
  EXPECT_NEAR(tau, 5.0 * 0.5 / kFx, 1e-15);  // a = 0.5 px: 5.459 mm
  ExpectPureTranslation(u.T_c_w, tau);
}

TEST(WeightedPose, ZeroSaliencyUnderTheClusterLeavesOnlyTheFloorsPull) {
  Scene s = MakeScene();
  const cv::Mat map = SaliencyMap();
  ASSERT_TRUE(saliency::KeypointWeights(map, s.frame.features.keypoints, {.floor = kFloor}, &s.frame.weights).ok());
  const Solved w = Refine(s);
  EXPECT_EQ(w.inliers, kPoints);

  // What the optimiser received: each keypoint's (p + b) / 255, p read by hand from the map (0 on the cluster,
  // 255 on the others), information 1 (level 0) and the keypoint's undistorted pixel.
  ASSERT_EQ(w.observations.size(), static_cast<std::size_t>(kPoints));
  for (int o = 0; o < kPoints; ++o) {
    const int k = w.keypoints[o];
    const double p = k < kCluster ? 0.0 : 255.0;
    EXPECT_EQ(map.at<std::uint8_t>(static_cast<int>(std::lround(s.frame.features.keypoints[k].y)),
                                   static_cast<int>(std::lround(s.frame.features.keypoints[k].x))),
              p)
        << k;
    EXPECT_FLOAT_EQ(static_cast<float>(w.observations[o].weight), static_cast<float>((p + kFloor) / 255.0)) << k;
    EXPECT_EQ(w.observations[o].information, 1.0);
    EXPECT_EQ(w.observations[o].uv, s.frame.features.undistorted[k]);
    EXPECT_FALSE(w.observations[o].outlier) << k;
  }

  const double tau = PredictedTau(kClusterWeight, kCorrectWeight);
  EXPECT_NEAR(tau, kDepth * (64.0 / 3188.0) / kFx, 1e-10);  // a = 64 / 3188 px: 0.219 mm (float weights: 1e-11)
  ExpectPureTranslation(w.T_c_w, tau);

  // Against the baseline: the weighted pose is 24.9 times closer to the truth, and the whole improvement is the
  // difference of the two closed forms.
  const Solved u = Refine(MakeScene());
  const double e_u = (u.T_c_w * TruePose().inverse()).translation().norm();
  const double e_w = (w.T_c_w * TruePose().inverse()).translation().norm();
  EXPECT_NEAR(e_u - e_w, PredictedTau(1.0, 1.0) - tau, 2e-11);
  EXPECT_NEAR(e_u / e_w, PredictedTau(1.0, 1.0) / tau, 1e-6);  // 24.906
}

// The tracker's options unchanged (ORB-SLAM's stopping rule): LM stops short of T* along the weak direction (see
// the top), by 0.9 % of tau unweighted and 0.06 % weighted on this scene; the bounds below, 2 % of tau and 1e-4 of
// the other components' scale, allow for that and still pin the improvement to the closed form's 24.9 x.
TEST(WeightedPose, TheTrackersOwnOptionsKeepTheImprovement) {
  Scene s = MakeScene();
  ASSERT_TRUE(
      saliency::KeypointWeights(SaliencyMap(), s.frame.features.keypoints, {.floor = kFloor}, &s.frame.weights).ok());
  const Solved w = Refine(s, kernels::ba::PoseOptimizerOptions{});
  const Solved u = Refine(MakeScene(), kernels::ba::PoseOptimizerOptions{});
  ASSERT_EQ(w.inliers, kPoints);
  ASSERT_EQ(u.inliers, kPoints);
  const double tau_w = PredictedTau(kClusterWeight, kCorrectWeight), tau_u = PredictedTau(1.0, 1.0);
  const SE3d D_w = w.T_c_w * TruePose().inverse(), D_u = u.T_c_w * TruePose().inverse();
  EXPECT_NEAR(D_w.translation().x(), tau_w, 0.02 * tau_w);
  EXPECT_NEAR(D_u.translation().x(), tau_u, 0.02 * tau_u);
  EXPECT_LT(D_w.translation().norm(), D_u.translation().norm() / 20.0);
}

}  // namespace
}  // namespace attslam::tracking
