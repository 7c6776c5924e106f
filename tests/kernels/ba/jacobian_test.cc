// Analytic Jacobians of both residual types against central differences of their own Plus() (the perturbation
// they state), and the pinhole Plus() against the matrix exponential of hat(xi) (runtime/core/lie.h convention).
#include <gtest/gtest.h>

#include <random>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/rotation.h"

namespace attslam::kernels::ba {
namespace {

// exp of a 4x4 matrix by its power series: exact enough for |xi| < 1 with 30 terms.
Eigen::Matrix4d ExpSeries(const Eigen::Matrix4d& A) {
  Eigen::Matrix4d sum = Eigen::Matrix4d::Identity(), term = Eigen::Matrix4d::Identity();
  for (int k = 1; k < 30; ++k) {
    term = term * A / k;
    sum += term;
  }
  return sum;
}

Eigen::Matrix4d HatSE3(const Eigen::Matrix<double, 6, 1>& xi) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = Hat(xi.tail<3>());  // omega
  m.topRightCorner<3, 1>() = xi.head<3>();      // upsilon
  return m;
}

struct Rng {
  std::mt19937_64 gen{7};
  double U(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  Eigen::Vector3d U3(double s) { return {U(-s, s), U(-s, s), U(-s, s)}; }
};

template <class Model>
CameraState RandomCamera(Rng& rng) {
  Camera c;
  c.q_c_w = ExpSO3(rng.U3(2.0));
  c.t_c_w = rng.U3(1.0);
  if constexpr (Model::kCamDim == 6) {
    c.intrinsics = {rng.U(300, 600), rng.U(300, 600), rng.U(200, 400), rng.U(150, 300)};
  } else {
    c.intrinsics = {rng.U(300, 900), rng.U(-0.3, 0.3), rng.U(-0.1, 0.1), 0.0};
  }
  return CameraState::From(c);
}

// A point 2..6 in front of the camera (pinhole looks down +z, BAL down -z).
template <class Model>
Eigen::Vector3d PointInFront(const CameraState& c, Rng& rng) {
  const double sign = Model::kCamDim == 6 ? 1.0 : -1.0;
  const Eigen::Vector3d p_c(rng.U(-1, 1), rng.U(-1, 1), sign * rng.U(2, 6));
  return c.R.transpose() * (p_c - c.t);
}

template <class Model>
void CheckJacobians(int trials) {
  Rng rng;
  for (int t = 0; t < trials; ++t) {
    const CameraState cam = RandomCamera<Model>(rng);
    const Eigen::Vector3d X = PointInFront<Model>(cam, rng);
    const Eigen::Vector2d uv(rng.U(-100, 100), rng.U(-100, 100));
    Eigen::Vector2d r, r_only;
    typename Model::CameraJacobian jc;
    Eigen::Matrix<double, 2, 3> jp;
    const double depth = Model::Linearize(cam, X, uv, &r, &jc, &jp);
    ASSERT_GT(depth, 0.0);
    ASSERT_GT(Model::Residual(cam, X, uv, &r_only), 0.0);
    ASSERT_LT((r - r_only).norm(), 1e-12 * (1.0 + r.norm()));

    const double h = 1e-6;
    for (int i = 0; i < Model::kCamDim; ++i) {
      double dp[Model::kCamDim] = {}, dm[Model::kCamDim] = {};
      dp[i] = h;
      dm[i] = -h;
      CameraState cp, cm;
      Model::Plus(cam, dp, &cp);
      Model::Plus(cam, dm, &cm);
      Eigen::Vector2d rp, rm;
      Model::Residual(cp, X, uv, &rp);
      Model::Residual(cm, X, uv, &rm);
      const Eigen::Vector2d numeric = (rp - rm) / (2 * h);
      const double scale = std::max(1.0, jc.col(i).norm());
      ASSERT_LT((jc.col(i) - numeric).norm(), 1e-6 * scale)
          << "camera column " << i << " trial " << t << "\nanalytic " << jc.col(i).transpose() << "\nnumeric  "
          << numeric.transpose();
    }
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[i] = h;
      Eigen::Vector2d rp, rm;
      Model::Residual(cam, X + e, uv, &rp);
      Model::Residual(cam, X - e, uv, &rm);
      const Eigen::Vector2d numeric = (rp - rm) / (2 * h);
      ASSERT_LT((jp.col(i) - numeric).norm(), 1e-6 * std::max(1.0, jp.col(i).norm())) << "point column " << i;
    }
  }
}

// The solver's path: LinearizeScaled picks the weight from the residual and scales both row-major Jacobians.
template <class Model>
void CheckScaledJacobians() {
  Rng rng;
  for (int t = 0; t < 50; ++t) {
    const CameraState cam = RandomCamera<Model>(rng);
    const Eigen::Vector3d X = PointInFront<Model>(cam, rng);
    const Eigen::Vector2d uv(rng.U(-100, 100), rng.U(-100, 100));
    Eigen::Vector2d r, r_scaled;
    typename Model::CameraJacobian jc;
    Eigen::Matrix<double, 2, 3> jp;
    Model::Linearize(cam, X, uv, &r, &jc, &jp);
    double seen = 0.0;
    const auto weight = [&](const Eigen::Vector2d& res) {
      seen = res.norm();
      return 0.37;
    };
    Eigen::Matrix<double, 2, Model::kCamDim, Eigen::RowMajor> jc_s;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jp_s;
    Model::LinearizeScaled(cam, X, uv, weight, &r_scaled, jc_s.data(), jp_s.data());
    ASSERT_DOUBLE_EQ(seen, r.norm());
    ASSERT_LT((r_scaled - r).norm(), 1e-12 * (1.0 + r.norm()));
    ASSERT_LT((jc_s - 0.37 * jc).norm(), 1e-12 * jc.norm());
    ASSERT_LT((jp_s - 0.37 * jp).norm(), 1e-12 * jp.norm());
  }
}

TEST(BaJacobians, PinholeMatchesCentralDifferences) {
  CheckJacobians<PinholeModel>(200);
}
TEST(BaJacobians, ScaledRowMajorJacobiansAreTheWeightedOnes) {
  CheckScaledJacobians<PinholeModel>();
  CheckScaledJacobians<BalModel>();
}
TEST(BaJacobians, BalMatchesCentralDifferences) {
  CheckJacobians<BalModel>(200);
}

TEST(BaJacobians, PinholePlusIsLeftExpOfHatUpsilonOmega) {
  Rng rng;
  for (int t = 0; t < 50; ++t) {
    const CameraState cam = RandomCamera<PinholeModel>(rng);
    Eigen::Matrix<double, 6, 1> xi;
    xi << rng.U3(0.5), rng.U3(0.8);
    CameraState out;
    PinholeModel::Plus(cam, xi.data(), &out);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = cam.R;
    T.topRightCorner<3, 1>() = cam.t;
    const Eigen::Matrix4d expected = ExpSeries(HatSE3(xi)) * T;
    ASSERT_LT((out.R - expected.topLeftCorner<3, 3>()).norm(), 1e-12);
    ASSERT_LT((out.t - expected.topRightCorner<3, 1>()).norm(), 1e-12);
  }
}

TEST(BaJacobians, BalPlusRotatesOnTheLeftAndAddsTheRest) {
  Rng rng;
  const CameraState cam = RandomCamera<BalModel>(rng);
  double d[9] = {0.1, -0.2, 0.3, 0.01, 0.02, -0.03, 5.0, 0.01, -0.002};
  CameraState out;
  BalModel::Plus(cam, d, &out);
  const Eigen::Matrix3d expected = ExpSO3(Eigen::Vector3d(0.01, 0.02, -0.03)).toRotationMatrix() * cam.R;
  EXPECT_LT((out.R - expected).norm(), 1e-14);
  EXPECT_LT((out.t - cam.t - Eigen::Vector3d(0.1, -0.2, 0.3)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(out.k[0], cam.k[0] + 5.0);
  EXPECT_DOUBLE_EQ(out.k[1], cam.k[1] + 0.01);
  EXPECT_DOUBLE_EQ(out.k[2], cam.k[2] - 0.002);
}

TEST(BaJacobians, AngleAxisRoundTrip) {
  Rng rng;
  for (int t = 0; t < 100; ++t) {
    Eigen::Vector3d aa = rng.U3(1.8);
    if (aa.norm() > M_PI - 1e-3) aa *= (M_PI - 1e-3) / aa.norm();
    const Eigen::Quaterniond q = QuaternionFromAngleAxis(aa);
    EXPECT_LT((AngleAxisFromQuaternion(q) - aa).norm(), 1e-12);
    // Rodrigues: R = I + sin(t)/t [a]x + (1 - cos t)/t^2 [a]x^2.
    const double th = aa.norm();
    const Eigen::Matrix3d A = Hat(aa);
    const Eigen::Matrix3d R =
        Eigen::Matrix3d::Identity() + std::sin(th) / th * A + (1 - std::cos(th)) / (th * th) * A * A;
    EXPECT_LT((q.toRotationMatrix() - R).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace attslam::kernels::ba
