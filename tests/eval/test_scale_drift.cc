// The per-window Sim(3) scale of eval/scale_drift.h on hand-built trajectories with known scales.
#include <gtest/gtest.h>

#include "runtime/eval/association.h"
#include "runtime/eval/evaluate.h"
#include "runtime/eval/scale_drift.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

// 400 poses at 20 Hz = 20 s of a helix; its path is about 0.5 m per second.
constexpr int kPoses = 400;

// The estimate: the ground truth seen through S, i.e. est = S^-1 gt, so the fitted scale est -> gt is S.scale().
Trajectory Through(const Trajectory& gt, double scale) {
  const Sim3d S(scale, ExpSO3(Eigen::Vector3d(0.2, -0.4, 0.9)), Eigen::Vector3d(1, 2, 3));
  return testing::Transformed(gt, S.inverse());
}

TEST(ScaleDrift, ConsistentScaleGivesRatioOne) {
  const Trajectory gt = testing::Helix(kPoses);
  const Trajectory est = Through(gt, 3.0);
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  auto d = ComputeScaleDrift(gt, est, *assoc);
  ASSERT_TRUE(d.ok()) << d.status().message();
  // Windows start every 5 s over 0 .. 19.95 s: 0, 5, 10, 15; the last (15 .. 25) holds 5 s of poses.
  ASSERT_EQ(d->windows.size(), 4u);
  EXPECT_EQ(d->windows[0].pairs, 200u);
  EXPECT_EQ(d->windows[3].pairs, 100u);
  EXPECT_EQ(d->counted, 4u);
  for (const ScaleWindow& w : d->windows) {
    EXPECT_NEAR(w.scale, 3.0, 1e-9);
    EXPECT_LT(w.rmse_m, 1e-9);
  }
  ASSERT_TRUE(d->ratio.has_value());
  EXPECT_NEAR(*d->ratio, 1.0, 1e-12);
}

TEST(ScaleDrift, ScaleJumpBetweenHalvesIsTheRatio) {
  // A map that shrinks 2.5x at t = 10 s, as a monocular map does: the estimate moves on from where it is, its
  // steps 1/2 of the ground truth's before and 1/5 after (rotated into its own frame).
  const Trajectory gt = testing::Helix(kPoses);
  const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0.2, -0.4, 0.9)).toRotationMatrix();
  Trajectory est = gt;
  est.poses[0].T_w_x.translation() = Eigen::Vector3d(1, 2, 3);
  for (int k = 1; k < kPoses; ++k) {
    const double s = k < kPoses / 2 ? 2.0 : 5.0;
    const Eigen::Vector3d step = gt.poses[k].T_w_x.translation() - gt.poses[k - 1].T_w_x.translation();
    est.poses[k].T_w_x.translation() = est.poses[k - 1].T_w_x.translation() + R * step / s;
  }
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  auto d = ComputeScaleDrift(gt, est, *assoc);
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d->windows.size(), 4u);
  EXPECT_NEAR(d->windows[0].scale, 2.0, 1e-9);  // 0 .. 10 s: all at scale 2
  EXPECT_NEAR(d->windows[2].scale, 5.0, 1e-9);  // 10 .. 20 s: all at scale 5
  EXPECT_GT(d->windows[1].scale, 2.0);          // 5 .. 15 s straddles the kink: in between, and no exact fit
  EXPECT_LT(d->windows[1].scale, 5.0);
  EXPECT_GT(d->windows[1].rmse_m, 0.01);
  EXPECT_NEAR(d->min_scale, 2.0, 1e-9);
  EXPECT_NEAR(d->max_scale, 5.0, 1e-9);
  EXPECT_EQ(d->worst_low, 0u);
  ASSERT_TRUE(d->ratio.has_value());
  EXPECT_NEAR(*d->ratio, 2.5, 1e-9);
}

TEST(ScaleDrift, StandStillWindowsDoNotCount) {
  // The ground truth stands still for the first 10 s (every pose the first one), then moves; the estimate of the
  // stand-still is noise at a wild scale, which must not count.
  Trajectory gt = testing::Helix(kPoses);
  for (int k = 1; k < kPoses / 2; ++k) gt.poses[k].T_w_x = gt.poses[0].T_w_x;
  Trajectory est = Through(gt, 4.0);
  for (int k = 1; k < kPoses / 2; ++k) {
    est.poses[k].T_w_x.translation() += Eigen::Vector3d(1e-3 * (k % 3), -1e-3 * (k % 5), 2e-3 * (k % 2));
  }
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  auto d = ComputeScaleDrift(gt, est, *assoc);
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d->windows.size(), 4u);
  EXPECT_FALSE(d->windows[0].counted);  // no path at all
  EXPECT_EQ(d->windows[0].gt_path_m, 0.0);
  EXPECT_EQ(d->windows[0].scale, 0.0);
  EXPECT_TRUE(d->windows[2].counted);
  EXPECT_NEAR(d->windows[2].scale, 4.0, 1e-9);
  ASSERT_TRUE(d->ratio.has_value());
  // Window 1 (5 .. 15 s) holds the end of the stand-still: its fit is not exact, but near 4.
  EXPECT_LT(*d->ratio, 1.05);

  ScaleDriftOptions strict;
  strict.min_path_m = 1e6;  // nothing counts
  auto none = ComputeScaleDrift(gt, est, *assoc, strict);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->counted, 0u);
  EXPECT_FALSE(none->ratio.has_value());
}

TEST(ScaleDrift, PairOrderDoesNotMatterAndGapsLeaveNoEmptyWindow) {
  const Trajectory gt = testing::Helix(kPoses);
  Trajectory est = Through(gt, 1.5);
  // A 6 s gap in the estimate (tracking lost): frames 100 .. 219 missing.
  est.poses.erase(est.poses.begin() + 100, est.poses.begin() + 220);
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  Association reversed = *assoc;
  std::reverse(reversed.pairs.begin(), reversed.pairs.end());
  auto d = ComputeScaleDrift(gt, est, *assoc);
  auto r = ComputeScaleDrift(gt, est, reversed);
  ASSERT_TRUE(d.ok() && r.ok());
  ASSERT_EQ(d->windows.size(), r->windows.size());
  for (std::size_t i = 0; i < d->windows.size(); ++i) {
    EXPECT_EQ(d->windows[i].pairs, r->windows[i].pairs);
    EXPECT_NEAR(d->windows[i].scale, r->windows[i].scale, 1e-12);
    EXPECT_GT(d->windows[i].pairs, 0u);
  }
}

TEST(ScaleDrift, RejectsBadOptions) {
  const Trajectory gt = testing::Helix(50);
  auto assoc = AssociateByTime(gt, gt);
  ASSERT_TRUE(assoc.ok());
  ScaleDriftOptions o;
  o.window_s = 0;
  EXPECT_FALSE(ComputeScaleDrift(gt, gt, *assoc, o).ok());
  o = {};
  o.step_s = -1;
  EXPECT_FALSE(ComputeScaleDrift(gt, gt, *assoc, o).ok());
  o = {};
  o.min_pairs = 2;
  EXPECT_FALSE(ComputeScaleDrift(gt, gt, *assoc, o).ok());
}

TEST(ScaleDrift, EvaluateComputesItWhenAsked) {
  const Trajectory gt = testing::Helix(kPoses);
  const Trajectory est = Through(gt, 2.0);
  EvalOptions o;
  auto plain = Evaluate(gt, est, o);
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->scale_drift.has_value());
  o.scale_windows = ScaleDriftOptions{};
  auto with = Evaluate(gt, est, o);
  ASSERT_TRUE(with.ok());
  ASSERT_TRUE(with->scale_drift.has_value());
  EXPECT_NEAR(*with->scale_drift->ratio, 1.0, 1e-9);
  o.scale_windows->window_s = -3;
  EXPECT_FALSE(Evaluate(gt, est, o).ok());
}

}  // namespace
}  // namespace attslam::eval
