#include "runtime/geometry/triangulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace attslam::geometry {
namespace {

Eigen::Matrix3d TestK() {
  Eigen::Matrix3d K;
  K << 458.0, 0.0, 367.0, 0.0, 457.0, 248.0, 0.0, 0.0, 1.0;
  return K;
}

// Two world -> camera poses looking at the points around (0, 0, 5) of the world, 0.8 m apart.
struct TwoCameras {
  SE3d T_c1_w = SE3d(ExpSO3(Eigen::Vector3d(0.02, -0.05, 0.01)), Eigen::Vector3d(0.1, -0.2, 0.3));
  SE3d T_c2_w = SE3d(ExpSO3(Eigen::Vector3d(-0.03, 0.08, 0.02)), Eigen::Vector3d(-0.7, 0.1, 0.4));
};

Eigen::Vector2d Project(const Eigen::Matrix3d& K, const SE3d& T_c_w, const Eigen::Vector3d& p_w) {
  return (K * (T_c_w * p_w)).hnormalized();
}

std::vector<Eigen::Vector3d> RandomPoints(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> xy(-2.0, 2.0), z(3.0, 9.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(xy(rng), xy(rng), z(rng));
  return pts;
}

TEST(TriangulateDlt, RecoversPointsExactlyWithoutNoise) {
  const Eigen::Matrix3d K = TestK();
  const TwoCameras cams;
  const Matrix34d P1 = K * cams.T_c1_w.matrix3x4();
  const Matrix34d P2 = K * cams.T_c2_w.matrix3x4();
  double max_rel = 0.0;
  for (const Eigen::Vector3d& p_w : RandomPoints(200, 1)) {
    Eigen::Vector3d X;
    ASSERT_TRUE(TriangulateDlt(P1, P2, Project(K, cams.T_c1_w, p_w), Project(K, cams.T_c2_w, p_w), &X));
    max_rel = std::max(max_rel, (X - p_w).norm() / p_w.norm());
  }
  EXPECT_LT(max_rel, 1e-10);
}

TEST(TriangulateDlt, WorksInNormalisedCoordinates) {
  const TwoCameras cams;
  const Matrix34d P1 = cams.T_c1_w.matrix3x4();  // [R | t]: x = normalised coordinates
  const Matrix34d P2 = cams.T_c2_w.matrix3x4();
  for (const Eigen::Vector3d& p_w : RandomPoints(50, 2)) {
    Eigen::Vector3d X;
    ASSERT_TRUE(TriangulateDlt(P1, P2, (cams.T_c1_w * p_w).hnormalized(), (cams.T_c2_w * p_w).hnormalized(), &X));
    EXPECT_LT((X - p_w).norm(), 1e-10 * p_w.norm());
  }
}

TEST(TriangulateDlt, ParallelRaysOrNonFiniteInputFail) {
  const Eigen::Matrix3d K = TestK();
  // Pure translation along x: the same pixel in both views is a ray pair meeting only at infinity.
  const Matrix34d P1 = K * SE3d().matrix3x4();
  const Matrix34d P2 = K * SE3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-1.0, 0.0, 0.0)).matrix3x4();
  Eigen::Vector3d X(7.0, 7.0, 7.0);
  const Eigen::Vector2d x(300.0, 200.0);
  EXPECT_FALSE(TriangulateDlt(P1, P2, x, x, &X));
  EXPECT_EQ(X, Eigen::Vector3d(7.0, 7.0, 7.0)) << "untouched on failure";
  const Eigen::Vector2d bad(std::numeric_limits<double>::quiet_NaN(), 1.0);
  EXPECT_FALSE(TriangulateDlt(P1, P2, bad, x, &X));
  // A small disparity along the baseline gives a finite point again: depth = f b / disparity.
  ASSERT_TRUE(TriangulateDlt(P1, P2, x, x - Eigen::Vector2d(4.58, 0.0), &X));
  EXPECT_NEAR(X.z(), 100.0, 1e-8);
}

TEST(FundamentalFromPoses, SatisfiesEpipolarConstraintForProjectedPoints) {
  const Eigen::Matrix3d K1 = TestK();
  Eigen::Matrix3d K2;
  K2 << 500.0, 0.5, 320.0, 0.0, 505.0, 240.0, 0.0, 0.0, 1.0;
  const TwoCameras cams;
  const Eigen::Matrix3d F21 = FundamentalFromPoses(cams.T_c1_w, cams.T_c2_w, K1, K2);
  const Eigen::Matrix3d F21_unit = F21 / F21.norm();
  ASSERT_NEAR(F21.determinant() / std::pow(F21.norm(), 3), 0.0, 1e-12) << "rank 2";
  double max_algebraic = 0.0, max_line = 0.0, max_sampson = 0.0;
  for (const Eigen::Vector3d& p_w : RandomPoints(200, 3)) {
    const Eigen::Vector2d x1 = Project(K1, cams.T_c1_w, p_w);
    const Eigen::Vector2d x2 = Project(K2, cams.T_c2_w, p_w);
    max_algebraic = std::max(max_algebraic, std::abs(x2.homogeneous().dot(F21_unit * x1.homogeneous())));
    max_line = std::max(max_line, EpipolarLineDistanceSquared(F21, x1, x2));
    max_sampson = std::max(max_sampson, SampsonDistanceSquared(F21, x1, x2));
  }
  EXPECT_LT(max_algebraic, 1e-9);
  EXPECT_LT(max_line, 1e-18);  // pixels^2
  EXPECT_LT(max_sampson, 1e-18);
  // Same camera centre: no epipolar geometry.
  const SE3d T_c3_w = SE3d(ExpSO3(Eigen::Vector3d(0.1, 0.0, 0.0)), Eigen::Vector3d::Zero()) * cams.T_c1_w;
  EXPECT_LT(FundamentalFromPoses(cams.T_c1_w, T_c3_w, K1, K1).norm(), 1e-12);
}

TEST(EpipolarDistances, MeasurePixelOffsetsFromTheLine) {
  const Eigen::Matrix3d K = TestK();
  const TwoCameras cams;
  const Eigen::Matrix3d F21 = FundamentalFromPoses(cams.T_c1_w, cams.T_c2_w, K, K);
  for (const Eigen::Vector3d& p_w : RandomPoints(20, 4)) {
    const Eigen::Vector2d x1 = Project(K, cams.T_c1_w, p_w);
    const Eigen::Vector2d x2 = Project(K, cams.T_c2_w, p_w);
    const Eigen::Vector3d l2 = F21 * x1.homogeneous();
    const Eigen::Vector2d normal = l2.head<2>().normalized();
    const Eigen::Vector2d along(-normal.y(), normal.x());
    for (const double d : {0.5, 1.0, 3.0}) {
      // d pixels across the line: d^2; along the line: 0 (the line is straight).
      EXPECT_NEAR(EpipolarLineDistanceSquared(F21, x1, x2 + d * normal), d * d, 1e-9);
      EXPECT_NEAR(EpipolarLineDistanceSquared(F21, x1, x2 + 10.0 * d * along), 0.0, 1e-9);
      // Sampson shares the error between both images in the ratio of the line gradients: at most the one-sided
      // distance, and exactly d^2 |l2|^2 / (|l2|^2 + |l1|^2) (lines' normal parts) for an offset across l2.
      const double sampson = SampsonDistanceSquared(F21, x1, x2 + d * normal);
      EXPECT_GT(sampson, 0.0);
      EXPECT_LE(sampson, d * d * (1.0 + 1e-12));
      const Eigen::Vector3d l1 = F21.transpose() * (x2 + d * normal).homogeneous();
      const double share = l2.head<2>().squaredNorm() / (l2.head<2>().squaredNorm() + l1.head<2>().squaredNorm());
      EXPECT_NEAR(sampson, d * d * share, 1e-9);
    }
  }
  // Undefined line (F = 0): +inf rather than a division by zero.
  EXPECT_TRUE(
      std::isinf(EpipolarLineDistanceSquared(Eigen::Matrix3d::Zero(), Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4))));
  EXPECT_TRUE(
      std::isinf(SampsonDistanceSquared(Eigen::Matrix3d::Zero(), Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4))));
}

TEST(ParallaxCosine, IsTheCosineOfTheAngleBetweenTheRays) {
  const Eigen::Vector3d c1 = Eigen::Vector3d::Zero(), c2(1.0, 0.0, 0.0);
  EXPECT_NEAR(ParallaxCosine(Eigen::Vector3d(0.0, 0.0, 1.0), c1, c2), 1.0 / std::numbers::sqrt2, 1e-15);  // 45 deg
  EXPECT_NEAR(ParallaxCosine(Eigen::Vector3d(0.5, 0.0, 0.5), c1, c2), 0.0, 1e-15);                        // 90 deg
  EXPECT_NEAR(ParallaxCosine(Eigen::Vector3d(0.5, 0.0, 1e9), c1, c2), 1.0, 1e-15);                        // far
  // Symmetric in the centres, invariant to a common translation and scale.
  const Eigen::Vector3d X(0.3, -0.2, 4.0), o(5.0, 6.0, 7.0);
  const double c = ParallaxCosine(X, c1, c2);
  EXPECT_DOUBLE_EQ(c, ParallaxCosine(X, c2, c1));
  EXPECT_NEAR(c, ParallaxCosine(3.0 * X + o, 3.0 * c1 + o, 3.0 * c2 + o), 1e-14);
  // Small baseline b at depth z: angle ~ b / z.
  EXPECT_NEAR(std::acos(ParallaxCosine(Eigen::Vector3d(0.0, 0.0, 10.0), c1, Eigen::Vector3d(0.01, 0.0, 0.0))), 1e-3,
              1e-8);
  EXPECT_EQ(ParallaxCosine(c1, c1, c2), 1.0);  // X at a centre: no parallax defined
}

}  // namespace
}  // namespace attslam::geometry
