#include <gtest/gtest.h>

#include <random>

#include "runtime/eval/alignment.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

Eigen::Matrix3Xd RandomPoints(int n, std::mt19937& rng, double extent = 10.0) {
  std::uniform_real_distribution<double> u(-extent, extent);
  Eigen::Matrix3Xd p(3, n);
  for (int k = 0; k < n; ++k) p.col(k) = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

Eigen::Matrix3Xd Apply(const Sim3d& S, const Eigen::Matrix3Xd& p) {
  Eigen::Matrix3Xd out(3, p.cols());
  for (Eigen::Index k = 0; k < p.cols(); ++k) out.col(k) = S * Eigen::Vector3d(p.col(k));
  return out;
}

double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return LogSO3(a.inverse() * b).norm();
}

TEST(EvalUmeyama, RecoversExactSim3FromNoiselessPoints) {
  std::mt19937 rng(7);
  const Eigen::Matrix3Xd x = RandomPoints(50, rng);
  const Sim3d S_true = testing::ExampleSim3();
  auto S = UmeyamaAlignment(x, Apply(S_true, x), /*with_scale=*/true);
  ASSERT_TRUE(S.ok()) << S.status().ToString();
  EXPECT_NEAR(S->scale(), 2.5, 1e-12);
  EXPECT_LT(RotationAngleBetween(S->unit_quaternion(), S_true.unit_quaternion()), 1e-12);
  EXPECT_LT((S->translation() - S_true.translation()).norm(), 1e-11);
}

TEST(EvalUmeyama, RecoversExactSe3FromNoiselessPoints) {
  std::mt19937 rng(8);
  const Eigen::Matrix3Xd x = RandomPoints(3, rng);  // the minimum
  const Sim3d T_true(1.0, ExpSO3(Eigen::Vector3d(-2.0, 0.5, 0.7)), Eigen::Vector3d(-1, 2, 3));
  auto S = UmeyamaAlignment(x, Apply(T_true, x), /*with_scale=*/false);
  ASSERT_TRUE(S.ok()) << S.status().ToString();
  EXPECT_DOUBLE_EQ(S->scale(), 1.0);
  EXPECT_LT(RotationAngleBetween(S->unit_quaternion(), T_true.unit_quaternion()), 1e-12);
  EXPECT_LT((S->translation() - T_true.translation()).norm(), 1e-12);
}

TEST(EvalUmeyama, RecoversSim3FromNoisyPoints) {
  // 2000 points in a 20 m cube, 1 cm isotropic noise on the destination: the estimate error shrinks like
  // sigma / (extent sqrt(n)); bounds are a few times that, far below what a wrong solution would give.
  std::mt19937 rng(9);
  const Eigen::Matrix3Xd x = RandomPoints(2000, rng);
  const Sim3d S_true = testing::ExampleSim3();
  Eigen::Matrix3Xd y = Apply(S_true, x);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (Eigen::Index k = 0; k < y.cols(); ++k) y.col(k) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  auto S = UmeyamaAlignment(x, y, true);
  ASSERT_TRUE(S.ok());
  EXPECT_NEAR(S->scale(), 2.5, 1e-4);
  EXPECT_LT(RotationAngleBetween(S->unit_quaternion(), S_true.unit_quaternion()), 1e-4);
  EXPECT_LT((S->translation() - S_true.translation()).norm(), 2e-3);
  // The fit is least squares: its residual is no larger than that of the true transform.
  const double r_fit = (y - Apply(*S, x)).squaredNorm();
  const double r_true = (y - Apply(S_true, x)).squaredNorm();
  EXPECT_LE(r_fit, r_true);
}

TEST(EvalUmeyama, ReflectionCaseGivesARotation) {
  // The destination is a mirror image (z -> -z) of the source: the best orthogonal fit is a reflection, and
  // the det correction must return the best proper rotation instead (det +1).
  std::mt19937 rng(10);
  Eigen::Matrix3Xd x = RandomPoints(30, rng);
  Eigen::Matrix3Xd y = x;
  y.row(2) *= -1.0;
  auto S = UmeyamaAlignment(x, y, true);
  ASSERT_TRUE(S.ok());
  EXPECT_NEAR(S->rotation().determinant(), 1.0, 1e-12);
  // Without the correction U V^T = diag(1, 1, -1) would fit exactly; with it the residual is positive.
  const double r_fit = (y - Apply(*S, x)).squaredNorm();
  EXPECT_GT(r_fit, 1.0);
  // ... and the rotation is a minimum among rotations: turning it slightly (translation refitted) never helps.
  const Eigen::Vector3d mu_x = x.rowwise().mean(), mu_y = y.rowwise().mean();
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    const Eigen::Quaterniond q = ExpSO3(1e-3 * axis) * S->unit_quaternion();
    const Sim3d turned(S->scale(), q, mu_y - S->scale() * (q * mu_x));
    EXPECT_GE((y - Apply(turned, x)).squaredNorm(), r_fit);
  }

  Eigen::Matrix3Xd planar = x;
  planar.row(2).setZero();
  const Sim3d S_true(1.5, ExpSO3(Eigen::Vector3d(0.4, 0.2, -0.9)), Eigen::Vector3d(1, 1, 1));
  // Noiseless planar points: Sigma has rank 2, and U V^T is a reflection or a rotation depending on the sign
  // the SVD gives the null singular vector; the correction must always pick the exact rotation.
  auto P = UmeyamaAlignment(planar, Apply(S_true, planar), true);
  ASSERT_TRUE(P.ok()) << P.status().ToString();
  EXPECT_NEAR(P->rotation().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(P->scale(), 1.5, 1e-12);
  EXPECT_LT(RotationAngleBetween(P->unit_quaternion(), S_true.unit_quaternion()), 1e-10);
}

TEST(EvalUmeyama, DegenerateAndTooFewPoints) {
  Eigen::Matrix3Xd line(3, 5);
  for (int k = 0; k < 5; ++k) line.col(k) = Eigen::Vector3d(k, 2.0 * k, -1.0 * k);
  auto a = UmeyamaAlignment(line, line, true);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kNumerical);
  EXPECT_NE(a.status().message().find("collinear"), std::string::npos);

  Eigen::Matrix3Xd same(3, 4);
  same.colwise() = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(UmeyamaAlignment(same, same, false).status().code(), StatusCode::kNumerical);

  Eigen::Matrix3Xd two(3, 2);
  two << 0, 1, 0, 1, 0, 1;
  auto b = UmeyamaAlignment(two, two, false);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(b.status().message().find("at least 3"), std::string::npos);

  EXPECT_EQ(UmeyamaAlignment(Eigen::Matrix3Xd(3, 4), Eigen::Matrix3Xd(3, 5), true).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(EvalAlignTrajectories, AlignsAssociatedPositions) {
  const Trajectory gt = testing::Helix(40);
  const Sim3d S_true = testing::ExampleSim3();
  // est = S_true^-1 * gt, so aligning est onto gt must give S_true back.
  const Trajectory est = testing::Transformed(gt, S_true.inverse(), "est.txt");
  auto assoc = AssociateByTime(gt, est);
  ASSERT_TRUE(assoc.ok());
  auto sim3 = AlignTrajectories(gt, est, *assoc, Alignment::kSim3);
  ASSERT_TRUE(sim3.ok()) << sim3.status().ToString();
  EXPECT_NEAR(sim3->scale, 2.5, 1e-12);
  EXPECT_LT((sim3->S_gt_est.translation() - S_true.translation()).norm(), 1e-10);

  auto none = AlignTrajectories(gt, est, *assoc, Alignment::kNone);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->scale, 1.0);
  EXPECT_TRUE(none->S_gt_est.matrix().isIdentity(0.0));

  auto se3 = AlignTrajectories(gt, est, *assoc, Alignment::kSe3);
  ASSERT_TRUE(se3.ok());
  EXPECT_EQ(se3->scale, 1.0);
}

TEST(EvalAlignTrajectories, NeedsThreePairs) {
  const Trajectory gt = testing::Helix(2);
  Trajectory est = gt;
  est.source = "short.txt";
  auto assoc = AssociateByIndex(gt, est);
  ASSERT_TRUE(assoc.ok());
  auto r = AlignTrajectories(gt, est, *assoc, Alignment::kSe3);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("at least 3 associated pose pairs, found 2"), std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("short.txt"), std::string::npos);
  EXPECT_TRUE(AlignTrajectories(gt, est, *assoc, Alignment::kNone).ok());
}

TEST(EvalAlignTrajectories, ParseAlignmentNames) {
  EXPECT_EQ(*ParseAlignment("none"), Alignment::kNone);
  EXPECT_EQ(*ParseAlignment("se3"), Alignment::kSe3);
  EXPECT_EQ(*ParseAlignment("sim3"), Alignment::kSim3);
  auto bad = ParseAlignment("affine");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("none, se3 or sim3"), std::string::npos);
}

}  // namespace
}  // namespace attslam::eval
