// PoseRefiner on exact projections: it recovers a known pose from a perturbed guess, drops the matches it finds
// to be outliers, leaves everything alone below 3 matches, and hands each keypoint's weight and its level's
// information to the optimiser (the Hessian scales with both; a down-weighted biased subset stops pulling).
#include "runtime/tracking/pose_refinement.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <vector>

#include "tests/tracking/tracking_test_util.h"

namespace attslam::tracking {
namespace {

using namespace test_util;  // NOLINT(build/namespaces)

// The true pose: a camera at (0.3, -0.1, 0.2) turned by (2, -3, 1) degrees.
SE3d TruePose() {
  const SE3d T_w_c(ExpSO3(Eigen::Vector3d(2.0, -3.0, 1.0) * (std::numbers::pi / 180.0)), Eigen::Vector3d(0.3, -0.1, 0.2));
  return T_w_c.inverse();
}

double PoseError(const SE3d& a, const SE3d& b) { return (a * b.inverse()).Log().norm(); }

struct Scene {
  std::shared_ptr<const map::LocalMapSnapshot> snap;
  TrackedFrame frame;
};

// 30 points seen by the true camera on a 6 x 5 pixel grid at depths 4..8 m; keypoint k observes point k exactly,
// at `level`. The frame's pose is the guess: the true pose moved by 5 cm and 1 degree.
Scene MakeScene(int level = 0) {
  Scene s;
  SnapshotBuilder b;
  const SE3d T = TruePose();
  int k = 0;
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 6; ++col, ++k) {
      const Eigen::Vector2d uv(80.0 + 110.0 * col, 60.0 + 90.0 * row);
      const double z = 4.0 + (k % 5);
      const Eigen::Vector3d p_c((uv.x() - kCx) / kFx * z, (uv.y() - kCy) / kFy * z, z);
      b.AddPoint(k, T.inverse() * p_c);
      AddKeypoint(&s.frame, Pixel(T, T.inverse() * p_c), Descriptor{}, level);
    }
  }
  Finish(&s.frame);
  for (int i = 0; i < k; ++i) s.frame.point_slot[i] = i;
  s.frame.T_c_w = SE3d(ExpSO3(Eigen::Vector3d(0.01, -0.015, 0.005)), Eigen::Vector3d(0.03, 0.04, -0.02)) * T;
  s.snap = b.Build();
  return s;
}

PoseRefiner MakeRefiner() { return PoseRefiner(kernels::ba::PoseOptimizerOptions{}, TestCamera()); }

TEST(PoseRefiner, RecoversTheTruePoseFromAPerturbedGuess) {
  Scene s = MakeScene();
  ASSERT_GT(PoseError(s.frame.T_c_w, TruePose()), 0.02);
  PoseRefiner r = MakeRefiner();
  EXPECT_EQ(r.Refine(*s.snap, TestPyramid(), s.frame.weights, &s.frame), 30);
  EXPECT_LT(PoseError(s.frame.T_c_w, TruePose()), 1e-7);
  EXPECT_EQ(r.last_result().num_inliers, 30);
  EXPECT_TRUE(r.last_result().covariance_valid);
  for (int k = 0; k < 30; ++k) EXPECT_EQ(s.frame.point_slot[k], k);
}

TEST(PoseRefiner, DropsTheMatchesItClassifiesAsOutliers) {
  Scene s = MakeScene();
  // Keypoints 4 and 17 are 40 px away from their points' projections: chi^2 = 1600 > 5.991.
  s.frame.features.undistorted[4].x() += 40.0;
  s.frame.features.undistorted[17].y() -= 40.0;
  PoseRefiner r = MakeRefiner();
  EXPECT_EQ(r.Refine(*s.snap, TestPyramid(), s.frame.weights, &s.frame), 28);
  EXPECT_EQ(s.frame.point_slot[4], -1);
  EXPECT_EQ(s.frame.point_slot[17], -1);
  EXPECT_EQ(s.frame.NumMatches(), 28);
  EXPECT_LT(PoseError(s.frame.T_c_w, TruePose()), 1e-7);  // the last round runs on the inliers only
}

TEST(PoseRefiner, FewerThanThreeMatchesSolveNothing) {
  Scene s = MakeScene();
  PoseRefiner r = MakeRefiner();
  ASSERT_EQ(r.Refine(*s.snap, TestPyramid(), s.frame.weights, &s.frame), 30);  // a result to keep
  Scene t = MakeScene();
  for (int k = 2; k < 30; ++k) t.frame.point_slot[k] = -1;
  const SE3d guess = t.frame.T_c_w;
  EXPECT_EQ(r.Refine(*t.snap, TestPyramid(), t.frame.weights, &t.frame), 0);
  EXPECT_EQ(PoseError(t.frame.T_c_w, guess), 0.0);
  EXPECT_EQ(t.frame.point_slot[0], 0);
  EXPECT_EQ(t.frame.point_slot[1], 1);
  EXPECT_EQ(r.last_result().num_inliers, 30);  // the last solve's result stays
}

// At the solution the residuals are zero, so the Hessian is sum_o weight_o information_o J_o' J_o (no robust
// down-weighting): halving every weight halves it, and level 1 (information 1 / 1.2^2) divides it by 1.44.
TEST(PoseRefiner, WeightsAndLevelInformationReachTheOptimiser) {
  Scene base = MakeScene(0), halved = MakeScene(0), level1 = MakeScene(1);
  halved.frame.weights.assign(30, 0.5f);
  PoseRefiner r = MakeRefiner();
  ASSERT_EQ(r.Refine(*base.snap, TestPyramid(), base.frame.weights, &base.frame), 30);
  const kernels::ba::Matrix6 H = r.last_result().hessian;
  ASSERT_EQ(r.Refine(*halved.snap, TestPyramid(), halved.frame.weights, &halved.frame), 30);
  EXPECT_LT((r.last_result().hessian - 0.5 * H).norm(), 1e-6 * H.norm());
  ASSERT_EQ(r.Refine(*level1.snap, TestPyramid(), level1.frame.weights, &level1.frame), 30);
  EXPECT_LT((r.last_result().hessian - H / 1.44).norm(), 1e-6 * H.norm());
}

TEST(PoseRefiner, ADownWeightedBiasedSubsetNoLongerPullsThePose) {
  // Keypoints 0..9 are 1.5 px off (chi^2 = 2.25: inliers). With weight 1 they bias the pose; with weight 1e-3
  // the other 20 decide it.
  auto biased = [] {
    Scene s = MakeScene();
    for (int k = 0; k < 10; ++k) s.frame.features.undistorted[k].x() += 1.5;
    return s;
  };
  Scene equal = biased(), weighted = biased();
  for (int k = 0; k < 10; ++k) weighted.frame.weights[k] = 1e-3f;
  PoseRefiner r = MakeRefiner();
  EXPECT_EQ(r.Refine(*equal.snap, TestPyramid(), equal.frame.weights, &equal.frame), 30);
  EXPECT_EQ(r.Refine(*weighted.snap, TestPyramid(), weighted.frame.weights, &weighted.frame), 30);
  const double e_equal = PoseError(equal.frame.T_c_w, TruePose());
  const double e_weighted = PoseError(weighted.frame.T_c_w, TruePose());
  EXPECT_GT(e_equal, 1e-4);
  EXPECT_LT(e_weighted, e_equal / 100);
}

}  // namespace
}  // namespace attslam::tracking
