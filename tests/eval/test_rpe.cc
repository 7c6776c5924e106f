#include <gtest/gtest.h>

#include <cmath>

#include "runtime/eval/association.h"
#include "runtime/eval/metrics.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

TEST(EvalRpe, ZeroForAWorldTransformedEstimate) {
  const Trajectory gt = testing::Helix(50);
  const Trajectory est =
      testing::Transformed(gt, Sim3d(SE3d(ExpSO3(Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(4, 5, 6))));
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  RpeOptions o;
  o.delta = 3;
  auto r = ComputeRpe(gt, est, *assoc, Sim3d(), o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // Positions 0, 3, ..., 48: 16 consecutive pairs.
  ASSERT_EQ(r->pairs.size(), 16u);
  EXPECT_EQ(r->pairs.front(), std::make_pair(std::size_t{0}, std::size_t{3}));
  EXPECT_EQ(r->pairs.back(), std::make_pair(std::size_t{45}, std::size_t{48}));
  EXPECT_LT(r->translation.max, 1e-12);
  EXPECT_LT(r->rotation.max, 1e-12);
}

TEST(EvalRpe, ScaleErrorIsRemovedBySim3) {
  const Trajectory gt = testing::Helix(50);
  const Sim3d S = testing::ExampleSim3();
  const Trajectory est = testing::Transformed(gt, S.inverse());
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  RpeOptions o;
  auto raw = ComputeRpe(gt, est, *assoc, Sim3d(), o);
  ASSERT_TRUE(raw.ok());
  // Scale 1/2.5: every relative translation is 60% too short; rotations stay exact.
  EXPECT_GT(raw->translation.mean, 0.05);
  EXPECT_LT(raw->rotation.max, 1e-12);
  auto aligned = ComputeRpe(gt, est, *assoc, S, o);
  ASSERT_TRUE(aligned.ok());
  EXPECT_LT(aligned->translation.max, 1e-12);
}

TEST(EvalRpe, OneDisplacedPoseGivesTwoKnownTranslationErrors) {
  // P_m = Q_m with its position moved by d (world): pairs (m-1, m) and (m, m+1) have translation error |d| and
  // no rotation error; every other pair is exact.
  const Trajectory gt = testing::Helix(21);
  Trajectory est = gt;
  const Eigen::Vector3d d(0.06, 0.0, -0.08);  // |d| = 0.1
  est.poses[10].T_w_x.translation() += d;
  auto assoc = AssociateByIndex(gt, est);
  ASSERT_TRUE(assoc.ok());
  auto r = ComputeRpe(gt, est, *assoc, Sim3d(), RpeOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->translation.count, 20u);
  EXPECT_NEAR(r->translation.max, 0.1, 1e-12);
  EXPECT_NEAR(r->translation.sse, 2 * 0.01, 1e-12);
  EXPECT_NEAR(r->translation.rmse, std::sqrt(0.02 / 20), 1e-12);
  EXPECT_NEAR(r->translation.median, 0.0, 1e-12);
  EXPECT_LT(r->rotation.max, 1e-12);
}

TEST(EvalRpe, OneRotatedPoseGivesItsAngleTwice) {
  // P_m = Q_m Exp(w): the relative rotation error of both pairs through m is |w| (E = Exp(w), and
  // Q_ij^-1 Exp(-w) Q_ij, a rotation by the same angle).
  const Trajectory gt = testing::Helix(11);
  Trajectory est = gt;
  const Eigen::Vector3d w(0.02, -0.01, 0.02);  // |w| = 0.03 rad
  est.poses[4].T_w_x = SE3d(est.poses[4].T_w_x.unit_quaternion() * ExpSO3(w), est.poses[4].T_w_x.translation());
  auto assoc = AssociateByIndex(gt, est);
  ASSERT_TRUE(assoc.ok());
  auto r = ComputeRpe(gt, est, *assoc, Sim3d(), RpeOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->rotation.max, 0.03, 1e-12);
  EXPECT_NEAR(r->rotation.sse, 2 * 0.03 * 0.03, 1e-12);
  EXPECT_NEAR(r->rotation.min, 0.0, 1e-12);
}

Trajectory StraightLine(int n, double step) {
  Trajectory t;
  t.source = "line";
  for (int k = 0; k < n; ++k)
    t.poses.push_back({k * 100'000'000LL, SE3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(step * k, 0, 0))});
  return t;
}

TEST(EvalRpe, DeltaInMetresMarksThePathEachTimeItReachesDelta) {
  // 1 m per pose, delta 2.5 m: the path reaches 2.5 m at position 3, then again 3 poses later, ...
  const Trajectory gt = StraightLine(20, 1.0);
  auto assoc = AssociateByIndex(gt, gt);
  ASSERT_TRUE(assoc.ok());
  RpeOptions o;
  o.delta = 2.5;
  o.unit = DeltaUnit::kMetres;
  auto r = ComputeRpe(gt, gt, *assoc, Sim3d(), o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const std::vector<std::pair<std::size_t, std::size_t>> expected = {{3, 6}, {6, 9}, {9, 12}, {12, 15}, {15, 18}};
  EXPECT_EQ(r->pairs, expected);
  // Along the estimate instead: an estimate at half speed reaches 2.5 m every 5 poses.
  const Trajectory slow = StraightLine(20, 0.5);
  o.path_from = PathFrom::kEstimate;
  auto s = ComputeRpe(gt, slow, *assoc, Sim3d(), o);
  ASSERT_TRUE(s.ok());
  const std::vector<std::pair<std::size_t, std::size_t>> expected_slow = {{5, 10}, {10, 15}};
  EXPECT_EQ(s->pairs, expected_slow);
  // Relative translation 2.5 m estimated vs 5 m true: error 2.5 m on every pair.
  EXPECT_NEAR(s->translation.min, 2.5, 1e-12);
  EXPECT_NEAR(s->translation.max, 2.5, 1e-12);
}

TEST(EvalRpe, DeltaTooLongOrInvalid) {
  const Trajectory gt = StraightLine(5, 1.0);
  auto assoc = AssociateByIndex(gt, gt);
  ASSERT_TRUE(assoc.ok());
  RpeOptions o;
  o.delta = 5;
  auto frames = ComputeRpe(gt, gt, *assoc, Sim3d(), o);
  ASSERT_FALSE(frames.ok());
  EXPECT_EQ(frames.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(frames.status().message().find("only 5 associated poses"), std::string::npos) << frames.status().message();
  o.delta = 4;
  EXPECT_TRUE(ComputeRpe(gt, gt, *assoc, Sim3d(), o).ok());
  o.delta = 1.5;
  EXPECT_EQ(ComputeRpe(gt, gt, *assoc, Sim3d(), o).status().code(), StatusCode::kInvalidArgument);
  o.delta = 0;
  EXPECT_EQ(ComputeRpe(gt, gt, *assoc, Sim3d(), o).status().code(), StatusCode::kInvalidArgument);

  o.unit = DeltaUnit::kMetres;
  o.delta = 3;  // 4 m of path: one mark at 3 m, no pair
  auto metres = ComputeRpe(gt, gt, *assoc, Sim3d(), o);
  ASSERT_FALSE(metres.ok());
  EXPECT_NE(metres.status().message().find("path is 4 m long"), std::string::npos) << metres.status().message();
  o.delta = -1;
  EXPECT_EQ(ComputeRpe(gt, gt, *assoc, Sim3d(), o).status().code(), StatusCode::kInvalidArgument);
}

TEST(EvalRpe, ParseDeltaUnitNames) {
  EXPECT_EQ(*ParseDeltaUnit("frames"), DeltaUnit::kFrames);
  EXPECT_EQ(*ParseDeltaUnit("m"), DeltaUnit::kMetres);
  EXPECT_FALSE(ParseDeltaUnit("deg").ok());
}

}  // namespace
}  // namespace attslam::eval
