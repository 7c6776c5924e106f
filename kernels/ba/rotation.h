// The small SO(3) / SE(3) math the BA kernel needs. kernels/ may not include runtime/, so this restates the
// conventions of runtime/core/lie.h rather than using it; they must stay identical:
//   T_c_w maps world to camera: p_c = R_c_w p_w + t_c_w.
//   se(3) tangent order (upsilon, omega): translation part first, rotation vector second.
//   Exp(xi) = exp(hat(xi)),  hat(xi) = [ [omega]x  upsilon ; 0 0 ];  "left" perturbation: T <- Exp(delta) * T.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace attslam::kernels::ba {

// [v]x: Hat(a) * b = a x b.
inline Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Exp of a rotation vector as a unit quaternion: q = (cos(t/2), sin(t/2) w / t), t = |w|. Below t = 1e-4 the
// truncated series sin(t/2)/t = 1/2 - t^2/48 and cos(t/2) = 1 - t^2/8 are exact to double precision.
inline Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& omega) {
  const double t2 = omega.squaredNorm();
  const double t = std::sqrt(t2);
  double real, imag;
  if (t < 1e-4) {
    real = 1.0 - t2 / 8.0;
    imag = 0.5 - t2 / 48.0;
  } else {
    real = std::cos(0.5 * t);
    imag = std::sin(0.5 * t) / t;
  }
  return Eigen::Quaterniond(real, imag * omega.x(), imag * omega.y(), imag * omega.z()).normalized();
}

// Rotation vector of a unit quaternion; angle in [0, pi] via atan2, well conditioned near 0 and near pi.
inline Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double n2 = q.vec().squaredNorm();
  const double n = std::sqrt(n2);
  const double factor = n < 1e-8 ? 2.0 / q.w() * (1.0 - n2 / (3.0 * q.w() * q.w())) : 2.0 * std::atan2(n, q.w()) / n;
  return factor * q.vec();
}

// V(omega) = Jl(omega) = I + (1 - cos t)/t^2 W + (t - sin t)/t^3 W^2, the translation part of Exp on SE(3):
// Exp((upsilon, omega)) = (Exp(omega), V(omega) upsilon).
inline Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& omega) {
  const Eigen::Matrix3d W = Hat(omega);
  const double t2 = omega.squaredNorm();
  double a, b;
  if (t2 < 1e-4) {
    a = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
    b = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
  } else {
    const double t = std::sqrt(t2);
    a = (1.0 - std::cos(t)) / t2;
    b = (t - std::sin(t)) / (t2 * t);
  }
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

// Left SE(3) update of a world-to-camera pose: T_c_w <- Exp(delta) * T_c_w, delta = (upsilon, omega).
inline void LeftUpdateSE3(const double* delta, Eigen::Quaterniond* q_c_w, Eigen::Vector3d* t_c_w) {
  const Eigen::Vector3d upsilon(delta[0], delta[1], delta[2]);
  const Eigen::Vector3d omega(delta[3], delta[4], delta[5]);
  const Eigen::Quaterniond dq = ExpSO3(omega);
  *t_c_w = dq * *t_c_w + LeftJacobianSO3(omega) * upsilon;
  *q_c_w = (dq * *q_c_w).normalized();
}

// Angle-axis (BAL, Ceres) <-> quaternion. The angle-axis vector is the rotation vector: the same as ExpSO3/LogSO3.
inline Eigen::Quaterniond QuaternionFromAngleAxis(const Eigen::Vector3d& aa) {
  return ExpSO3(aa);
}
inline Eigen::Vector3d AngleAxisFromQuaternion(const Eigen::Quaterniond& q) {
  return LogSO3(q);
}

}  // namespace attslam::kernels::ba
