#include <gtest/gtest.h>

#include "runtime/eval/evaluate.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

const SE3d kTbc(ExpSO3(Eigen::Vector3d(-1.2, 1.2, -1.2)), Eigen::Vector3d(-0.02, -0.06, 0.01));

TEST(EvalEvaluate, MonocularCameraEstimateAgainstBodyGroundTruth) {
  // Ground truth of the body at 200 Hz; the estimate is of the camera, in its own world frame and scale, at
  // 20 Hz: with the extrinsic and sim3 every error vanishes.
  const Trajectory gt = testing::Helix(600, 5'000'000);
  Trajectory sub;
  for (std::size_t k = 0; k < gt.size(); k += 10) sub.poses.push_back(gt.poses[k]);
  const Trajectory est = testing::Transformed(BodyToCamera(sub, kTbc), testing::ExampleSim3().inverse(), "est.txt");

  EvalOptions o;
  o.alignment = Alignment::kSim3;
  o.gt_T_b_c = kTbc;
  auto r = Evaluate(gt, est, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->gt_converted_to_camera);
  EXPECT_EQ(r->association.size(), 60u);
  EXPECT_NEAR(r->alignment.scale, 2.5, 1e-10);
  EXPECT_LT(r->ate.translation.max, 1e-10);
  EXPECT_LT(r->rpe.translation.max, 1e-10);
  EXPECT_LT(r->rpe.rotation.max, 1e-10);
  EXPECT_EQ(r->rpe.pairs.size(), 59u);

  // Without the extrinsic the lever arm and the rotation between body and camera show up.
  o.gt_T_b_c.reset();
  auto body = Evaluate(gt, est, o);
  ASSERT_TRUE(body.ok());
  EXPECT_FALSE(body->gt_converted_to_camera);
  EXPECT_GT(body->rpe.rotation.rmse, 0.5);
}

TEST(EvalEvaluate, LogRmseIgnoresTheAlignment) {
  const Trajectory gt = testing::Helix(30);
  Vector6d xi;
  xi << 0.0, 0.1, 0.0, 0.0, 0.0, 0.2;
  Trajectory est = gt;
  for (StampedPose& p : est.poses) p.T_w_x = p.T_w_x * SE3d::Exp(xi);
  EvalOptions o;
  o.alignment = Alignment::kSe3;
  auto r = Evaluate(gt, est, o);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->log_error.rmse, xi.norm(), 1e-12);
  EXPECT_EQ(r->log_error.count, 30u);
}

TEST(EvalEvaluate, ErrorsFromEachStep) {
  const Trajectory gt = testing::Helix(30);
  EvalOptions o;
  o.max_dt_s = -0.5;
  auto bad = Evaluate(gt, gt, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("max_dt"), std::string::npos);

  o = EvalOptions{};
  o.rpe.delta = 0.5;
  EXPECT_NE(Evaluate(gt, gt, o).status().message().find("whole number of frames"), std::string::npos);

  o = EvalOptions{};
  Trajectory late = gt;
  late.source = "late.txt";
  for (StampedPose& p : late.poses) p.t_ns += 1'000'000'000'000;
  auto no_overlap = Evaluate(gt, late, o);
  ASSERT_FALSE(no_overlap.ok());
  EXPECT_EQ(no_overlap.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(no_overlap.status().message().find("late.txt"), std::string::npos);

  o.rpe.delta = 1000;
  o.rpe.unit = DeltaUnit::kMetres;
  auto long_delta = Evaluate(gt, gt, o);
  ASSERT_FALSE(long_delta.ok());
  EXPECT_NE(long_delta.status().message().find("path is"), std::string::npos) << long_delta.status().message();

  o = EvalOptions{};
  o.pairing = Pairing::kByIndex;
  Trajectory shorter = gt;
  shorter.poses.pop_back();
  EXPECT_EQ(Evaluate(gt, shorter, o).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace attslam::eval
