#include <gtest/gtest.h>

#include <cmath>

#include "runtime/eval/association.h"
#include "runtime/eval/metrics.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

TEST(EvalSe3LogRmse, ConstantRightPerturbationGivesItsNorm) {
  // T_est = T_gt Exp(xi): Log(T_gt^-1 T_est) = xi exactly (|omega| < pi), so the RMSE is |xi|.
  const Trajectory gt = testing::Helix(30);
  Vector6d xi;
  xi << 0.1, -0.2, 0.05, 0.3, 0.0, -0.4;  // |upsilon|^2 = 0.0525, |omega| = 0.5
  Trajectory est = gt;
  for (StampedPose& p : est.poses) p.T_w_x = p.T_w_x * SE3d::Exp(xi);
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  const LogErrorResult r = ComputeSe3LogRmse(gt, est, *assoc);
  EXPECT_EQ(r.count, 30u);
  EXPECT_NEAR(r.rmse, xi.norm(), 1e-12);
  EXPECT_NEAR(r.rms_translation, std::sqrt(0.0525), 1e-12);
  EXPECT_NEAR(r.rms_rotation, 0.5, 1e-12);
}

TEST(EvalSe3LogRmse, MeanOfSquaredNormsOverPairs) {
  // Two of four poses perturbed by a pure translation of 1 and 3 m (in the body frame): sqrt((1 + 9) / 4).
  const Trajectory gt = testing::Helix(4);
  Trajectory est = gt;
  Vector6d a = Vector6d::Zero(), b = Vector6d::Zero();
  a(0) = 1.0;
  b(2) = 3.0;
  est.poses[1].T_w_x = est.poses[1].T_w_x * SE3d::Exp(a);
  est.poses[3].T_w_x = est.poses[3].T_w_x * SE3d::Exp(b);
  auto assoc = AssociateByIndex(gt, est);
  ASSERT_TRUE(assoc.ok());
  const LogErrorResult r = ComputeSe3LogRmse(gt, est, *assoc);
  EXPECT_NEAR(r.rmse, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(r.rms_rotation, 0.0, 1e-12);
}

}  // namespace
}  // namespace attslam::eval
