#include <gtest/gtest.h>

#include <cmath>

#include "runtime/eval/alignment.h"
#include "runtime/eval/association.h"
#include "runtime/eval/metrics.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

TEST(EvalAte, ConstantOffsetWithoutAlignmentAndZeroAfterSe3) {
  const Trajectory gt = testing::Helix(60);
  Trajectory est = gt;
  const Eigen::Vector3d c(0.3, -0.4, 1.2);  // |c| = 1.3
  for (StampedPose& p : est.poses) p.T_w_x.translation() += c;
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());

  const AteResult raw = ComputeAte(gt, est, *assoc, Sim3d());
  EXPECT_EQ(raw.translation.count, 60u);
  EXPECT_NEAR(raw.translation.rmse, 1.3, 1e-12);
  EXPECT_NEAR(raw.translation.mean, 1.3, 1e-12);
  EXPECT_NEAR(raw.translation.median, 1.3, 1e-12);
  EXPECT_NEAR(raw.translation.max, 1.3, 1e-12);
  EXPECT_NEAR(raw.translation.std, 0.0, 1e-12);

  auto al = AlignTrajectories(gt, est, *assoc, Alignment::kSe3);
  ASSERT_TRUE(al.ok());
  const AteResult aligned = ComputeAte(gt, est, *assoc, al->S_gt_est);
  EXPECT_LT(aligned.translation.max, 1e-12);
}

TEST(EvalAte, ScaledEstimateNeedsSim3) {
  const Trajectory gt = testing::Helix(60);
  const Sim3d S = testing::ExampleSim3();
  const Trajectory est = testing::Transformed(gt, S.inverse());  // a monocular estimate: own frame and scale
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  auto se3 = AlignTrajectories(gt, est, *assoc, Alignment::kSe3);
  auto sim3 = AlignTrajectories(gt, est, *assoc, Alignment::kSim3);
  ASSERT_TRUE(se3.ok() && sim3.ok());
  EXPECT_GT(ComputeAte(gt, est, *assoc, se3->S_gt_est).translation.rmse, 0.5);
  const AteResult r = ComputeAte(gt, est, *assoc, sim3->S_gt_est);
  EXPECT_LT(r.translation.max, 1e-10);
  EXPECT_NEAR(sim3->scale, 2.5, 1e-12);
}

TEST(EvalAte, KnownErrorsOnSomePoses) {
  // Offsets of 1, 2 and 2 m on three of ten poses, no alignment: errors {0 x7, 1, 2, 2}.
  const Trajectory gt = testing::Helix(10);
  Trajectory est = gt;
  est.poses[2].T_w_x.translation() += Eigen::Vector3d(1, 0, 0);
  est.poses[5].T_w_x.translation() += Eigen::Vector3d(0, 2, 0);
  est.poses[7].T_w_x.translation() += Eigen::Vector3d(0, 0, -2);
  auto assoc = AssociateByIndex(gt, est);
  ASSERT_TRUE(assoc.ok());
  const AteResult r = ComputeAte(gt, est, *assoc, Sim3d());
  ASSERT_EQ(r.errors.size(), 10u);
  EXPECT_NEAR(r.errors[5], 2.0, 1e-12);
  EXPECT_NEAR(r.translation.mean, 0.5, 1e-12);
  EXPECT_NEAR(r.translation.rmse, std::sqrt(0.9), 1e-12);
  EXPECT_NEAR(r.translation.sse, 9.0, 1e-12);
  EXPECT_NEAR(r.translation.median, 0.0, 1e-12);
  EXPECT_NEAR(r.translation.max, 2.0, 1e-12);
  EXPECT_NEAR(r.translation.min, 0.0, 1e-12);
}

TEST(EvalAte, AssociatesAcrossDifferentRates) {
  // Ground truth at 200 Hz, estimate at 20 Hz offset by 1 ms: only the associated ground-truth poses count.
  const Trajectory gt = testing::Helix(400, 5'000'000);
  Trajectory est;
  est.source = "est";
  for (std::size_t k = 0; k < gt.size(); k += 10)
    est.poses.push_back({gt.poses[k].t_ns + 1'000'000, gt.poses[k].T_w_x});
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  ASSERT_EQ(assoc->size(), 40u);
  EXPECT_LT(ComputeAte(gt, est, *assoc, Sim3d()).translation.max, 1e-15);
}

TEST(EvalBodyToCamera, ComposesTheExtrinsicOnTheRight) {
  const Trajectory body = testing::Helix(5);
  const SE3d T_b_c(ExpSO3(Eigen::Vector3d(-1.5, 0.0, -1.5)), Eigen::Vector3d(-0.0216, -0.0647, 0.0098));
  const Trajectory cam = BodyToCamera(body, T_b_c);
  EXPECT_EQ(cam.frame, "camera");
  ASSERT_EQ(cam.size(), body.size());
  for (std::size_t k = 0; k < cam.size(); ++k) {
    EXPECT_EQ(cam.poses[k].t_ns, body.poses[k].t_ns);
    const Eigen::Matrix4d expected = body.poses[k].T_w_x.matrix() * T_b_c.matrix();
    EXPECT_TRUE(cam.poses[k].T_w_x.matrix().isApprox(expected, 1e-12));
    // The camera centre is the body position plus R_w_b times the lever arm.
    const Eigen::Vector3d centre =
        body.poses[k].T_w_x.translation() + body.poses[k].T_w_x.rotation() * T_b_c.translation();
    EXPECT_LT((cam.poses[k].T_w_x.translation() - centre).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace attslam::eval
