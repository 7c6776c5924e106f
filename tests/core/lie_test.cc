#include "runtime/core/lie.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

namespace attslam {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Matrix distance for group elements and tangent vectors.
template <typename A, typename B>
double MaxAbsDiff(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

Eigen::Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// Rotation vectors over the whole range, including the near-singular angles 1e-9 and pi - 1e-6.
std::vector<Eigen::Vector3d> TestRotations() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.0, kPi - 1e-3);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 50; ++i) out.push_back(angle(rng) * RandomUnit(rng));
  for (double a : {0.0, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3, 5e-3, 1e-2, 0.5, kPi - 1e-3, kPi - 1e-6, kPi - 1e-9}) {
    out.push_back(a * RandomUnit(rng));
  }
  return out;
}

std::vector<Vector6d> TestTwists() {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.5);
  std::vector<Vector6d> out;
  for (const Eigen::Vector3d& w : TestRotations()) {
    Vector6d xi;
    xi << n(rng), n(rng), n(rng), w;
    out.push_back(xi);
  }
  return out;
}

SE3d RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(0.0, kPi);
  std::normal_distribution<double> n(0.0, 2.0);
  return SE3d(ExpSO3(angle(rng) * RandomUnit(rng)), Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

TEST(Lie, HatVee) {
  const Eigen::Vector3d a(0.3, -1.2, 2.0), b(-0.7, 0.4, 1.1);
  EXPECT_LT(MaxAbsDiff(Hat(a) * b, a.cross(b)), 1e-15);
  EXPECT_TRUE(Vee(Hat(a)) == a);
}

TEST(Lie, SO3ExpLogRoundTrip) {
  for (const Eigen::Vector3d& w : TestRotations()) {
    const Eigen::Quaterniond q = ExpSO3(w);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT(MaxAbsDiff(LogSO3(q), w), 1e-12) << "angle " << w.norm();
    // Through the matrix as well, which is what FromMatrix and readers go through.
    const Eigen::Quaterniond q2(q.toRotationMatrix());
    EXPECT_LT(MaxAbsDiff(LogSO3(q2), w), 1e-12) << "angle " << w.norm();
    // Against Eigen's AngleAxis for the rotation itself.
    if (w.norm() > 0) {
      const Eigen::Matrix3d R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
      EXPECT_LT(MaxAbsDiff(q.toRotationMatrix(), R), 1e-15);
    }
  }
  // Exactly pi and -q give the same rotation vector up to sign (w -> -w is the same rotation at pi).
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -2).normalized();
  const Eigen::Vector3d w_pi = LogSO3(Eigen::Quaterniond(Eigen::AngleAxisd(kPi, axis)));
  EXPECT_NEAR(w_pi.norm(), kPi, 1e-14);
  EXPECT_NEAR(std::abs(w_pi.normalized().dot(axis)), 1.0, 1e-14);
  Eigen::Quaterniond neg = ExpSO3(Eigen::Vector3d(0.1, 0.2, 0.3));
  neg.coeffs() = -neg.coeffs();
  EXPECT_LT(MaxAbsDiff(LogSO3(neg), Eigen::Vector3d(0.1, 0.2, 0.3)), 1e-15);
}

// Exp(w + d) ~ Exp(Jl(w) d) Exp(w): column i of Jl is d/dh Log(Exp(w + h e_i) Exp(w)^-1) at h = 0.
TEST(Lie, SO3LeftJacobianMatchesNumeric) {
  const double h = 1e-6;
  for (const Eigen::Vector3d& w : TestRotations()) {
    if (w.norm() > kPi - 1e-3) continue;  // w + h e_i would wrap around pi
    const Eigen::Quaterniond q_inv = ExpSO3(w).conjugate();
    Eigen::Matrix3d J_num;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(i);
      J_num.col(i) = (LogSO3(ExpSO3(w + e) * q_inv) - LogSO3(ExpSO3(w - e) * q_inv)) / (2 * h);
    }
    const Eigen::Matrix3d J = LeftJacobianSO3(w);
    EXPECT_LT(MaxAbsDiff(J, J_num), 1e-6) << "angle " << w.norm();
    EXPECT_LT(MaxAbsDiff(LeftJacobianInverseSO3(w) * J, Eigen::Matrix3d::Identity()), 1e-12) << "angle " << w.norm();
  }
}

TEST(Lie, SE3ExpLogRoundTrip) {
  for (const Vector6d& xi : TestTwists()) {
    const SE3d T = SE3d::Exp(xi);
    EXPECT_LT(MaxAbsDiff(T.Log(), xi), 1e-9) << xi.transpose();
    // Exp(xi) against the matrix exponential of hat(xi).
    EXPECT_LT(MaxAbsDiff(T.matrix(), Eigen::Matrix4d(SE3d::HatSE3(xi).exp())), 1e-12) << xi.transpose();
  }
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const SE3d T = RandomPose(rng);
    EXPECT_LT(MaxAbsDiff(SE3d::Exp(T.Log()).matrix(), T.matrix()), 1e-12);
  }
}

TEST(Lie, SE3Group) {
  std::mt19937 rng(5);
  for (int i = 0; i < 20; ++i) {
    const SE3d A = RandomPose(rng), B = RandomPose(rng);
    const Eigen::Vector3d p(0.3, -2.0, 4.5);
    EXPECT_LT(MaxAbsDiff((A * B).matrix(), A.matrix() * B.matrix()), 1e-12);
    EXPECT_LT(MaxAbsDiff((A * A.inverse()).matrix(), Eigen::Matrix4d::Identity()), 1e-14);
    EXPECT_LT(MaxAbsDiff((A * B) * p, A * (B * p)), 1e-12);
    EXPECT_LT(MaxAbsDiff(SE3d::FromMatrix(A.matrix()).matrix(), A.matrix()), 1e-14);
    EXPECT_LT(MaxAbsDiff(SE3d::FromMatrix3x4(A.matrix3x4()).matrix(), A.matrix()), 1e-14);
    EXPECT_LT(MaxAbsDiff(A.ToIsometry().matrix(), A.matrix()), 1e-15);
  }
  // A rotation block off by float-like noise comes back orthonormal, close to the input.
  Eigen::Matrix4d m = RandomPose(rng).matrix();
  Eigen::Matrix4d noisy = m;
  noisy.topLeftCorner<3, 3>() += 1e-6 * Eigen::Matrix3d::Random();
  const SE3d T = SE3d::FromMatrix(noisy);
  EXPECT_LT(MaxAbsDiff(T.rotation().transpose() * T.rotation(), Eigen::Matrix3d::Identity()), 1e-14);
  EXPECT_NEAR(T.rotation().determinant(), 1.0, 1e-14);
  EXPECT_LT(MaxAbsDiff(T.matrix(), m), 1e-5);
}

// T Exp(d) T^-1 = Exp(Adj(T) d).
TEST(Lie, SE3AdjointIdentity) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 0.5);
  for (int i = 0; i < 50; ++i) {
    const SE3d T = RandomPose(rng);
    Vector6d d;
    for (int j = 0; j < 6; ++j) d(j) = n(rng);
    const SE3d lhs = T * SE3d::Exp(d) * T.inverse();
    EXPECT_LT(MaxAbsDiff(lhs.matrix(), SE3d::Exp(T.Adj() * d).matrix()), 1e-12);
  }
}

TEST(Lie, SE3ActionJacobianLeftMatchesNumeric) {
  std::mt19937 rng(13);
  const double h = 1e-6;
  for (int i = 0; i < 20; ++i) {
    const SE3d T = RandomPose(rng);
    const Eigen::Vector3d p = 3.0 * RandomUnit(rng);
    Eigen::Matrix<double, 3, 6> J_num;
    for (int j = 0; j < 6; ++j) {
      const Vector6d e = h * Vector6d::Unit(j);
      J_num.col(j) = ((SE3d::Exp(e) * T) * p - (SE3d::Exp(-e) * T) * p) / (2 * h);
    }
    EXPECT_LT(MaxAbsDiff(T.ActionJacobianLeft(p), J_num), 1e-6);
  }
}

// Exp(xi + d) ~ Exp(Jl(xi) d) Exp(xi) ~ Exp(xi) Exp(Jr(xi) d).
TEST(Lie, SE3LeftRightJacobiansMatchNumeric) {
  const double h = 1e-6;
  for (const Vector6d& xi : TestTwists()) {
    if (xi.tail<3>().norm() > kPi - 1e-3) continue;
    const SE3d T_inv = SE3d::Exp(xi).inverse();
    Matrix6d Jl_num, Jr_num;
    for (int j = 0; j < 6; ++j) {
      const Vector6d e = h * Vector6d::Unit(j);
      const SE3d plus = SE3d::Exp(xi + e), minus = SE3d::Exp(xi - e);
      Jl_num.col(j) = ((plus * T_inv).Log() - (minus * T_inv).Log()) / (2 * h);
      Jr_num.col(j) = ((T_inv * plus).Log() - (T_inv * minus).Log()) / (2 * h);
    }
    const Matrix6d Jl = SE3d::LeftJacobian(xi);
    EXPECT_LT(MaxAbsDiff(Jl, Jl_num), 1e-6) << xi.transpose();
    EXPECT_LT(MaxAbsDiff(SE3d::RightJacobian(xi), Jr_num), 1e-6) << xi.transpose();
    EXPECT_LT(MaxAbsDiff(SE3d::LeftJacobianInverse(xi) * Jl, Matrix6d::Identity()), 1e-10) << xi.transpose();
  }
}

// Small-angle series must join the closed forms: at the angles where an implementation may switch, both sides
// of the switch agree to rounding.
TEST(Lie, JacobiansContinuousAcrossSeriesSwitches) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -0.5, 0.8).normalized();
  for (double t : {1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0}) {
    Vector6d a, b;
    a << 1.0, -2.0, 0.5, t * (1 - 1e-14) * axis;
    b << 1.0, -2.0, 0.5, t * (1 + 1e-14) * axis;
    EXPECT_LT(MaxAbsDiff(SE3d::LeftJacobian(a), SE3d::LeftJacobian(b)), 1e-14) << t;
    EXPECT_LT(MaxAbsDiff(SE3d::LeftJacobianInverse(a), SE3d::LeftJacobianInverse(b)), 1e-14) << t;
    // |dq/dw| <= 1/2, so the quaternions may differ by |a - b| / 2 = 1e-14 t.
    EXPECT_LT(MaxAbsDiff(ExpSO3(a.tail<3>()).coeffs(), ExpSO3(b.tail<3>()).coeffs()), 1e-15 + 1e-14 * t) << t;
    EXPECT_LT(MaxAbsDiff(LogSO3(ExpSO3(a.tail<3>())), a.tail<3>()), 4e-16 * std::max(1.0, t)) << t;
  }
}

// ------------------------------------------------------------------------------------------------ Sim(3)

std::vector<Vector7d> TestSim3Tangents() {
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Vector7d> out;
  const std::vector<double> sigmas = {0.0, 1e-12, 1e-9, -1e-6, 1e-3, -5e-3, 0.02, 0.7, -1.5, 2.5, -4.0};
  const std::vector<double> angles = {0.0, 1e-12, 1e-9, 1e-6, 5e-5, 2e-4, 5e-3, 0.02, 1.0, 2.5, kPi - 1e-6};
  for (double s : sigmas) {
    for (double a : angles) {
      Vector7d z;
      z << n(rng), n(rng), n(rng), a * RandomUnit(rng), s;
      out.push_back(z);
    }
  }
  return out;
}

Eigen::Matrix4d HatSim3(const Vector7d& z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = Hat(z.segment<3>(3)) + z(6) * Eigen::Matrix3d::Identity();
  m.topRightCorner<3, 1>() = z.head<3>();
  return m;
}

TEST(Lie, Sim3ExpMatchesMatrixExponential) {
  for (const Vector7d& z : TestSim3Tangents()) {
    const Eigen::Matrix4d expected = HatSim3(z).exp();
    const Eigen::Matrix4d got = Sim3d::Exp(z).matrix();
    EXPECT_LT(MaxAbsDiff(got, expected), 1e-12 * std::max(1.0, expected.cwiseAbs().maxCoeff())) << z.transpose();
  }
}

TEST(Lie, Sim3ExpLogRoundTrip) {
  for (const Vector7d& z : TestSim3Tangents()) {
    const Sim3d S = Sim3d::Exp(z);
    EXPECT_LT(MaxAbsDiff(S.Log(), z), 1e-9) << z.transpose();
    EXPECT_LT(MaxAbsDiff(Sim3d::Exp(S.Log()).matrix(), S.matrix()), 1e-12 * std::max(1.0, S.scale())) << z.transpose();
  }
}

TEST(Lie, Sim3GroupAndAdjoint) {
  std::mt19937 rng(19);
  std::normal_distribution<double> n(0.0, 0.4);
  for (int i = 0; i < 30; ++i) {
    const SE3d T = RandomPose(rng);
    const Sim3d S(std::exp(n(rng) * 3), T.unit_quaternion(), T.translation());
    const Sim3d S2(0.5, ExpSO3(Eigen::Vector3d(0.3, 0.1, -0.2)), Eigen::Vector3d(1, 2, 3));
    EXPECT_LT(MaxAbsDiff((S * S2).matrix(), S.matrix() * S2.matrix()), 1e-12);
    EXPECT_LT(MaxAbsDiff((S * S.inverse()).matrix(), Eigen::Matrix4d::Identity()), 1e-13);
    const Eigen::Vector3d p(1.0, -0.5, 2.0);
    EXPECT_LT(MaxAbsDiff(S * p, (S.matrix() * p.homogeneous()).head<3>()), 1e-12);
    Vector7d d;
    for (int j = 0; j < 7; ++j) d(j) = n(rng);
    const Sim3d lhs = S * Sim3d::Exp(d) * S.inverse();
    EXPECT_LT(MaxAbsDiff(lhs.matrix(), Sim3d::Exp(S.Adj() * d).matrix()), 1e-11);
  }
}

// S * T keeps the pose rigid: R_s R and s R_s t + t_s, i.e. the aligned camera centre is S applied to the centre.
TEST(Lie, Sim3TimesSE3) {
  std::mt19937 rng(23);
  for (int i = 0; i < 20; ++i) {
    const SE3d A = RandomPose(rng), T = RandomPose(rng);
    const Sim3d S(2.5, A.unit_quaternion(), A.translation());
    const SE3d aligned = S * T;
    EXPECT_LT(MaxAbsDiff(aligned.rotation(), A.rotation() * T.rotation()), 1e-14);
    EXPECT_LT(MaxAbsDiff(aligned.translation(), S * T.translation()), 1e-12);
    EXPECT_LT(MaxAbsDiff(aligned.rotation().transpose() * aligned.rotation(), Eigen::Matrix3d::Identity()), 1e-14);
    // Scale 1: the same as composing rigid motions; (S1 S2) T = S1 (S2 T).
    EXPECT_LT(MaxAbsDiff((Sim3d(A) * T).matrix(), (A * T).matrix()), 1e-12);
    const Sim3d S2(0.3, T.unit_quaternion(), Eigen::Vector3d(-1, 0, 2));
    EXPECT_LT(MaxAbsDiff(((S * S2) * T).matrix(), (S * (S2 * T)).matrix()), 1e-12);
    // Relative poses are scaled: (S T1)^-1 (S T2) has the translation of T1^-1 T2 times s.
    const SE3d T2 = RandomPose(rng);
    const SE3d rel = (S * T).inverse() * (S * T2);
    const SE3d rel0 = T.inverse() * T2;
    EXPECT_LT(MaxAbsDiff(rel.rotation(), rel0.rotation()), 1e-13);
    EXPECT_LT(MaxAbsDiff(rel.translation(), 2.5 * rel0.translation()), 1e-12);
  }
}

}  // namespace
}  // namespace attslam
