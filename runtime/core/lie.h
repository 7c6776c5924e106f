// SO(3), SE(3) and Sim(3) on Eigen.
//
// Naming convention, used everywhere in attslam (basalt / Sophus style):
//   T_a_b  maps coordinates in frame b to frame a:  p_a = T_a_b * p_b.  T_w_c maps camera to world (the camera's
//          pose in the world); T_c_w maps world to camera (what projection uses). T_a_c = T_a_b * T_b_c.
//   R_a_b, t_a_b  its rotation and translation;  p_a  a point expressed in frame a.
//   S_a_b  a Sim(3): p_a = s R_a_b p_b + t_a_b.
//
// Tangent vectors (Sophus' order, translation first):
//   se(3):  xi = (upsilon, omega)          upsilon in R^3 (translational part), omega in R^3 (rotation vector)
//   sim(3): zeta = (upsilon, omega, sigma) sigma = log(s)
//   Exp(xi) = exp(hat(xi)), with hat(xi) = [ [omega]x  upsilon ; 0 0 ].
//
// Perturbations: "left" means T <- Exp(delta) * T, "right" means T <- T * Exp(delta). Solvers state which one
// they use next to their Jacobians; the adjoint converts: T * Exp(d) = Exp(Adj(T) d) * T.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace attslam {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector7d = Eigen::Matrix<double, 7, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix7d = Eigen::Matrix<double, 7, 7>;
using Matrix34d = Eigen::Matrix<double, 3, 4>;

// [v]x, the matrix of the cross product: Hat(a) * b = a x b.
Eigen::Matrix3d Hat(const Eigen::Vector3d& v);
Eigen::Vector3d Vee(const Eigen::Matrix3d& m);

// SO(3) exponential and logarithm (rotation vector <-> unit quaternion), accurate near the identity and near pi.
Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& omega);
Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q);
// Left Jacobian of SO(3), Jl(w) = sum_k [w]x^k / (k+1)!; Exp(w + d) ~ Exp(Jl(w) d) Exp(w). Jr(w) = Jl(-w).
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& omega);
Eigen::Matrix3d LeftJacobianInverseSO3(const Eigen::Vector3d& omega);

class SE3d {
 public:
  SE3d() = default;  // identity
  SE3d(const Eigen::Quaterniond& q, const Eigen::Vector3d& t);  // q is normalised
  SE3d(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);     // R must be a rotation (re-orthonormalised)

  static SE3d Identity() { return {}; }
  // From a 4x4 or 3x4 homogeneous matrix whose rotation block is a rotation (re-orthonormalised).
  static SE3d FromMatrix(const Eigen::Matrix4d& m);
  static SE3d FromMatrix3x4(const Matrix34d& m);

  static SE3d Exp(const Vector6d& xi);
  Vector6d Log() const;
  static Eigen::Matrix4d HatSE3(const Vector6d& xi);

  const Eigen::Quaterniond& unit_quaternion() const { return q_; }
  Eigen::Matrix3d rotation() const { return q_.toRotationMatrix(); }
  const Eigen::Vector3d& translation() const { return t_; }
  Eigen::Vector3d& translation() { return t_; }
  Eigen::Matrix4d matrix() const;
  Matrix34d matrix3x4() const;

  SE3d inverse() const;
  SE3d operator*(const SE3d& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return q_ * p + t_; }

  // Adj(T) with T Exp(xi) T^-1 = Exp(Adj(T) xi); for (upsilon, omega) ordering Adj = [R  [t]x R; 0  R].
  Matrix6d Adj() const;

  // Jacobian of T * p with respect to a left perturbation Exp(delta) * T at delta = 0: [I  -[T p]x].
  Eigen::Matrix<double, 3, 6> ActionJacobianLeft(const Eigen::Vector3d& p) const;

  // SE(3) left and right Jacobians (6x6) and the left inverse, for pose-graph and error propagation:
  // Exp(xi + d) ~ Exp(Jl(xi) d) Exp(xi) ~ Exp(xi) Exp(Jr(xi) d).
  static Matrix6d LeftJacobian(const Vector6d& xi);
  static Matrix6d RightJacobian(const Vector6d& xi) { return LeftJacobian(-xi); }
  static Matrix6d LeftJacobianInverse(const Vector6d& xi);

  template <typename Scalar = double>
  Eigen::Transform<Scalar, 3, Eigen::Isometry> ToIsometry() const {
    Eigen::Transform<Scalar, 3, Eigen::Isometry> iso;
    iso.linear() = rotation().template cast<Scalar>();
    iso.translation() = t_.template cast<Scalar>();
    return iso;
  }

 private:
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
};

class Sim3d {
 public:
  Sim3d() = default;  // identity
  Sim3d(double scale, const Eigen::Quaterniond& q, const Eigen::Vector3d& t);
  explicit Sim3d(const SE3d& T) : Sim3d(1.0, T.unit_quaternion(), T.translation()) {}

  static Sim3d Exp(const Vector7d& zeta);
  Vector7d Log() const;

  double scale() const { return s_; }
  const Eigen::Quaterniond& unit_quaternion() const { return q_; }
  Eigen::Matrix3d rotation() const { return q_.toRotationMatrix(); }
  const Eigen::Vector3d& translation() const { return t_; }
  Eigen::Matrix4d matrix() const;

  Sim3d inverse() const;
  Sim3d operator*(const Sim3d& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return s_ * (q_ * p) + t_; }
  // Applied to a pose T_a_b (a rigid motion of the frame b in frame a), keeps the pose rigid:
  // rotation R_s R, translation s R_s t + t_s. This is how an aligned trajectory is formed.
  SE3d operator*(const SE3d& T) const;

  // Adj(S) with S Exp(zeta) S^-1 = Exp(Adj(S) zeta), (upsilon, omega, sigma) ordering.
  Matrix7d Adj() const;

 private:
  double s_ = 1.0;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
};

}  // namespace attslam
