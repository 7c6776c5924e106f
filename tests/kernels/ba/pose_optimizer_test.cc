// Pose-only optimisation: recovery, ORB-SLAM's outlier schedule with low-weight outliers, and the returned
// Hessian / covariance against a finite-difference Hessian of the cost.
#include <gtest/gtest.h>

#include <random>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/pose_optimizer.h"
#include "kernels/ba/rotation.h"

namespace attslam::kernels::ba {
namespace {

struct Scene {
  Camera truth, initial;
  std::vector<PoseObservation> obs;
  std::vector<char> corrupted;
};

Scene MakeScene(int n, double corrupted_fraction, double corrupted_weight, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  Scene s;
  s.truth.q_c_w = ExpSO3(Eigen::Vector3d(0.1, -0.3, 0.05));
  s.truth.t_c_w = Eigen::Vector3d(0.2, -0.1, 0.5);
  s.truth.intrinsics = {458.654, 457.296, 367.215, 248.375};
  const CameraState cs = CameraState::From(s.truth);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_c((U(gen) - 0.5) * 4, (U(gen) - 0.5) * 2.5, 2 + 6 * U(gen));
    PoseObservation o;
    o.p_w = cs.R.transpose() * (p_c - cs.t);
    const int octave = static_cast<int>(U(gen) * 4);
    const double sigma = std::pow(1.2, octave);
    o.information = 1.0 / (sigma * sigma);
    Eigen::Vector2d r;
    PinholeModel::Residual(cs, o.p_w, Eigen::Vector2d::Zero(), &r);
    o.uv = r + 0.7 * sigma * Eigen::Vector2d(N(gen), N(gen));
    o.weight = 0.3 + 0.7 * U(gen);
    const bool bad = U(gen) < corrupted_fraction;
    if (bad) {
      o.uv += Eigen::Vector2d(40.0 * (U(gen) - 0.5) + 25.0, 40.0 * (U(gen) - 0.5) - 25.0);
      o.weight = corrupted_weight;
    }
    s.obs.push_back(o);
    s.corrupted.push_back(bad ? 1 : 0);
  }
  s.initial = s.truth;
  s.initial.q_c_w = ExpSO3(Eigen::Vector3d(0.02, -0.015, 0.01)) * s.truth.q_c_w;
  s.initial.t_c_w += Eigen::Vector3d(0.05, -0.04, 0.03);
  return s;
}

double WeightedCost(const Camera& c, const std::vector<PoseObservation>& obs) {
  const CameraState cs = CameraState::From(c);
  double cost = 0.0;
  for (const PoseObservation& o : obs) {
    if (o.outlier) continue;
    Eigen::Vector2d r;
    PinholeModel::Residual(cs, o.p_w, o.uv, &r);
    cost += 0.5 * o.information * o.weight * r.squaredNorm();
  }
  return cost;
}

TEST(BaPoseOptimizer, RecoversThePoseAndFlagsLowWeightOutliers) {
  Scene s = MakeScene(300, 0.15, 0.05, 1);
  Camera cam = s.initial;
  Result<PoseOptimizerResult> r = OptimizePose(PoseOptimizerOptions{}, &cam, &s.obs);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->rounds_run, 4);
  EXPECT_LE(r->iterations, 40);
  EXPECT_LT(cam.q_c_w.angularDistance(s.truth.q_c_w), 2e-3);
  EXPECT_LT((cam.t_c_w - s.truth.t_c_w).norm(), 1e-2);
  int found = 0, bad = 0, false_alarms = 0;
  for (std::size_t i = 0; i < s.obs.size(); ++i) {
    if (s.corrupted[i]) {
      ++bad;
      found += s.obs[i].outlier ? 1 : 0;
    } else {
      false_alarms += s.obs[i].outlier ? 1 : 0;
    }
  }
  EXPECT_EQ(found, bad);
  EXPECT_LT(false_alarms, 0.1 * (s.obs.size() - bad));
  EXPECT_EQ(r->num_outliers, found + false_alarms);
  ASSERT_TRUE(r->covariance_valid) << r->message;
}

TEST(BaPoseOptimizer, HessianIsTheSecondDerivativeOfTheCostAndCovarianceItsInverse) {
  Scene s = MakeScene(150, 0.0, 1.0, 2);
  PoseOptimizerOptions o;
  o.rounds = 1;  // one round without a kernel: the Hessian is J' W J of the plain weighted cost
  o.robust_rounds = 0;
  o.iterations_per_round = 20;
  Camera cam = s.initial;
  Result<PoseOptimizerResult> r = OptimizePose(o, &cam, &s.obs);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->covariance_valid);
  for (PoseObservation& ob : s.obs) ob.outlier = false;  // the Hessian is that of the round's observations
  // Gauss-Newton Hessian J' W J from central differences of the residuals, in the left (upsilon, omega) chart.
  const CameraState cs = CameraState::From(cam);
  Matrix6 H = Matrix6::Zero();
  const double h = 1e-6;
  for (const PoseObservation& ob : s.obs) {
    Eigen::Matrix<double, 2, 6> J;
    for (int i = 0; i < 6; ++i) {
      double dp[6] = {}, dm[6] = {};
      dp[i] = h;
      dm[i] = -h;
      CameraState a, b;
      PinholeModel::Plus(cs, dp, &a);
      PinholeModel::Plus(cs, dm, &b);
      Eigen::Vector2d ra, rb;
      PinholeModel::Residual(a, ob.p_w, ob.uv, &ra);
      PinholeModel::Residual(b, ob.p_w, ob.uv, &rb);
      J.col(i) = (ra - rb) / (2 * h);
    }
    H += ob.information * ob.weight * J.transpose() * J;
  }
  EXPECT_LT((r->hessian - H).norm(), 1e-6 * H.norm());
  EXPECT_LT((r->covariance * r->hessian - Matrix6::Identity()).norm(), 1e-8);
  EXPECT_NEAR(r->log_det_covariance, -std::log(H.determinant()), 1e-6);
  // At the minimum the gradient vanishes: the cost rises quadratically along any direction.
  const double c0 = WeightedCost(cam, s.obs);
  for (int i = 0; i < 6; ++i) {
    double d[6] = {};
    d[i] = 1e-4;
    CameraState moved;
    PinholeModel::Plus(cs, d, &moved);
    Camera mc = cam;
    moved.WriteTo(&mc);
    EXPECT_NEAR(WeightedCost(mc, s.obs) - c0, 0.5 * 1e-8 * H(i, i), 2e-2 * 0.5 * 1e-8 * H(i, i));
  }
}

TEST(BaPoseOptimizer, TooFewObservationsGiveAnInvalidCovarianceNotACrash) {
  Scene s = MakeScene(2, 0.0, 1.0, 3);
  Camera cam = s.initial;
  Result<PoseOptimizerResult> r = OptimizePose(PoseOptimizerOptions{}, &cam, &s.obs);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->covariance_valid);
  EXPECT_FALSE(r->message.empty());
  EXPECT_TRUE(cam.t_c_w.allFinite());
}

TEST(BaPoseOptimizer, BadInputIsAnError) {
  Scene s = MakeScene(20, 0.0, 1.0, 4);
  Camera cam = s.initial;
  s.obs[3].information = -1.0;
  Result<PoseOptimizerResult> r = OptimizePose(PoseOptimizerOptions{}, &cam, &s.obs);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("observation 3"), std::string::npos) << r.status().message();
  std::vector<PoseObservation> none;
  EXPECT_FALSE(OptimizePose(PoseOptimizerOptions{}, &cam, &none).ok());
  PoseOptimizerOptions bad;
  bad.rounds = 0;
  EXPECT_FALSE(OptimizePose(bad, &cam, &s.obs).ok());
}

}  // namespace
}  // namespace attslam::kernels::ba
