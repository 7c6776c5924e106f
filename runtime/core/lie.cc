#include "runtime/core/lie.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "kernels/common/status.h"

namespace attslam {
namespace {

// Below these angles the closed forms lose digits to cancellation (1 - cos t, t - sin t, ...) or divide by zero,
// and truncated Taylor series are exact to double precision instead: the first dropped term is O(t^6) relative.
constexpr double kSmallAngle = 1e-4;
// Sim(3): below this norm of (omega, sigma) the matrix series of W is used (first dropped term ~ r^9 / 9!).
constexpr double kSmallSim3 = 1e-2;

// Nearest rotation to m (Frobenius), with det = +1: a rotation passes through unchanged to rounding.
Eigen::Quaterniond NearestRotation(const Eigen::Matrix3d& m) {
  const double orth_error = (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth_error < 1e-10 && m.determinant() > 0) return Eigen::Quaterniond(m).normalized();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  if ((u * v.transpose()).determinant() < 0) u.col(2) = -u.col(2);
  return Eigen::Quaterniond(Eigen::Matrix3d(u * v.transpose())).normalized();
}

// sum_{k>=0} (-1)^k (k+1)^weighted t^(2k) / (2k+n)!: the series of the Jacobian coefficients below, used for
// t < kSeriesAngle, where 10 terms reach double precision (t^20 / 20! < 1e-24).
constexpr double kSeriesAngle = 0.5;
double AltSeries(double t2, int n, bool weighted) {
  double fact = 1.0;
  for (int i = 2; i <= n; ++i) fact *= i;
  double sum = 0.0, pw = 1.0;
  for (int k = 0; k < 10; ++k) {
    sum += (k % 2 == 0 ? 1.0 : -1.0) * (weighted ? k + 1.0 : 1.0) * pw / fact;
    pw *= t2;
    fact *= (2.0 * k + n + 1) * (2.0 * k + n + 2);
  }
  return sum;
}

// Barfoot's Q(upsilon, omega): the upper-right block of the SE(3) left Jacobian (State Estimation for Robotics,
// eq. 7.86), with V = [upsilon]x, W = [omega]x, t = |omega|:
//   Q = 1/2 V + c1 (WV + VW + WVW) + c2 (WWV + VWW - 3 WVW) + c3 (WVWW + WWVW)
//   c1 = (t - sin t) / t^3,  c2 = (t^2 + 2 cos t - 2) / (2 t^4),  c3 = (2t - 3 sin t + t cos t) / (2 t^5).
// The closed forms lose digits as t -> 0 (c2 carries an error ~eps / t^4 into a term of size t^2 |upsilon|), so
// below kSeriesAngle their series sum_k (-1)^k t^2k / (2k+3)!, / (2k+4)! and (k+1) / (2k+5)! are used.
Eigen::Matrix3d QMatrix(const Eigen::Vector3d& upsilon, const Eigen::Vector3d& omega) {
  const Eigen::Matrix3d V = Hat(upsilon);
  const Eigen::Matrix3d W = Hat(omega);
  const double t2 = omega.squaredNorm();
  const double t = std::sqrt(t2);
  double c1, c2, c3;
  if (t < kSeriesAngle) {
    c1 = AltSeries(t2, 3, false);
    c2 = AltSeries(t2, 4, false);
    c3 = AltSeries(t2, 5, true);
  } else {
    const double s = std::sin(t), c = std::cos(t);
    const double t3 = t2 * t, t4 = t2 * t2, t5 = t4 * t;
    c1 = (t - s) / t3;
    c2 = (t2 + 2.0 * c - 2.0) / (2.0 * t4);
    c3 = (2.0 * t - 3.0 * s + t * c) / (2.0 * t5);
  }
  const Eigen::Matrix3d WV = W * V, VW = V * W, WVW = WV * W;
  return 0.5 * V + c1 * (WV + VW + WVW) + c2 * (W * WV + VW * W - 3.0 * WVW) + c3 * (WVW * W + W * WVW);
}

// M_n(sigma) = int_0^1 t^n e^(sigma t) dt for n = 0..4: power series for |sigma| <= 2, upward recursion
// M_n = (e^sigma - n M_{n-1}) / sigma beyond (it amplifies rounding by n/|sigma| <= 2 per step there).
void ExpMoments(double sigma, double m[5]) {
  if (std::abs(sigma) <= 2.0) {
    for (int n = 0; n < 5; ++n) {
      double term = 1.0, sum = 1.0 / (n + 1);  // sigma^j / j! / (n + j + 1)
      for (int j = 1; j < 60; ++j) {
        term *= sigma / j;
        const double add = term / (n + j + 1);
        sum += add;
        if (std::abs(add) < 1e-18 * std::abs(sum)) break;
      }
      m[n] = sum;
    }
    return;
  }
  const double e = std::exp(sigma);
  m[0] = std::expm1(sigma) / sigma;
  for (int n = 1; n < 5; ++n) m[n] = (e - n * m[n - 1]) / sigma;
}

// W(omega, sigma) = sum_k A^k / (k+1)! = int_0^1 exp(tA) dt with A = sigma I + [omega]x, the matrix with
// Exp(zeta).t = W upsilon. Since sigma I commutes with [omega]x, exp(tA) = e^(t sigma) exp(t [omega]x) and
//   W = C I + a [omega]x + b [omega]x^2,   C = int e^(t sigma) = expm1(sigma)/sigma,
//   a = int e^(t sigma) sin(t th)/th,      b = int e^(t sigma) (1 - cos(t th))/th^2      (th = |omega|).
Eigen::Matrix3d Sim3W(const Eigen::Vector3d& omega, double sigma) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Om = Hat(omega);
  const double th2 = omega.squaredNorm();
  const double th = std::sqrt(th2);
  if (th2 + sigma * sigma < kSmallSim3 * kSmallSim3) {
    // Horner on sum_{k=0..8} A^k / (k+1)!.
    const Eigen::Matrix3d A = sigma * I + Om;
    Eigen::Matrix3d W = I / 362880.0;  // 1/9!
    double fact = 362880.0;
    for (int k = 7; k >= 0; --k) {
      fact /= (k + 2);  // (k+1)!
      W = (A * W).eval() + I / fact;
    }
    return W;
  }
  const double C = sigma == 0.0 ? 1.0 : std::expm1(sigma) / sigma;
  double a, b;
  if (th < kSmallAngle) {
    // sin(t th)/th = t - t^3 th^2/6 + ...,  (1 - cos(t th))/th^2 = t^2/2 - t^4 th^2/24 + ...
    double m[5];
    ExpMoments(sigma, m);
    a = m[1] - th2 * m[3] / 6.0;
    b = m[2] / 2.0 - th2 * m[4] / 24.0;
  } else {
    // int_0^1 e^(t z) dt = (e^z - 1)/z for z = sigma + i th; a and b are its imaginary and real parts over th and
    // th^2. 1 - e^sigma cos th is formed as 2 sin^2(th/2) - expm1(sigma) cos th to keep its digits.
    const double s = std::exp(sigma);
    const double sin_t = std::sin(th), cos_t = std::cos(th);
    const double half_sin = std::sin(0.5 * th);
    const double one_minus_scos = 2.0 * half_sin * half_sin - std::expm1(sigma) * cos_t;
    const double c = th2 + sigma * sigma;
    a = (s * sin_t * sigma + one_minus_scos * th) / (th * c);
    b = (C - (-one_minus_scos * sigma + s * sin_t * th) / c) / th2;
  }
  return C * I + a * Om + b * Om * Om;
}

}  // namespace

Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& m) {
  return {m(2, 1), m(0, 2), m(1, 0)};
}

// q = (cos(t/2), sin(t/2) w/t), t = |w|; near 0, sin(t/2)/t = 1/2 - t^2/48 + t^4/3840.
Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& omega) {
  const double t2 = omega.squaredNorm();
  const double t = std::sqrt(t2);
  double real, imag_factor;
  if (t < kSmallAngle) {
    real = 1.0 - t2 / 8.0 + t2 * t2 / 384.0;
    imag_factor = 0.5 - t2 / 48.0 + t2 * t2 / 3840.0;
  } else {
    real = std::cos(0.5 * t);
    imag_factor = std::sin(0.5 * t) / t;
  }
  Eigen::Quaterniond q(real, imag_factor * omega.x(), imag_factor * omega.y(), imag_factor * omega.z());
  return q.normalized();
}

// With w >= 0 (q and -q are the same rotation), t = 2 atan2(|v|, w) lies in [0, pi]: atan2 stays well
// conditioned near pi (w -> 0), where acos(w) would not. Near 0, 2 atan2(n, w)/n = 2/w (1 - n^2/(3 w^2)).
Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double n2 = v.squaredNorm();
  const double n = std::sqrt(n2);
  const double w = q.w();
  double factor;
  if (n < kSmallAngle) {
    factor = 2.0 / w * (1.0 - n2 / (3.0 * w * w));
  } else {
    factor = 2.0 * std::atan2(n, w) / n;
  }
  return factor * v;
}

// Jl(w) = I + (1 - cos t)/t^2 W + (t - sin t)/t^3 W^2.
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& omega) {
  const Eigen::Matrix3d W = Hat(omega);
  const double t2 = omega.squaredNorm();
  const double t = std::sqrt(t2);
  double a, b;
  if (t < kSeriesAngle) {
    a = AltSeries(t2, 2, false);
    b = AltSeries(t2, 3, false);
  } else {
    const double half_sin = std::sin(0.5 * t);
    a = 2.0 * half_sin * half_sin / t2;  // (1 - cos t) / t^2 without cancellation
    b = (t - std::sin(t)) / (t2 * t);
  }
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

// Jl^-1(w) = I - W/2 + (1/t^2 - (1 + cos t)/(2 t sin t)) W^2; singular at t = 2 pi, never reached by LogSO3.
Eigen::Matrix3d LeftJacobianInverseSO3(const Eigen::Vector3d& omega) {
  const Eigen::Matrix3d W = Hat(omega);
  const double t2 = omega.squaredNorm();
  const double t = std::sqrt(t2);
  double b;
  if (t < 1e-2) {
    b = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  } else {
    b = 1.0 / t2 - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
  }
  return Eigen::Matrix3d::Identity() - 0.5 * W + b * W * W;
}

// ---------------------------------------------------------------------------------------------------- SE(3)

SE3d::SE3d(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : q_(q.normalized()), t_(t) {}
SE3d::SE3d(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) : q_(NearestRotation(R)), t_(t) {}

SE3d SE3d::FromMatrix(const Eigen::Matrix4d& m) {
  return SE3d(Eigen::Matrix3d(m.topLeftCorner<3, 3>()), Eigen::Vector3d(m.topRightCorner<3, 1>()));
}
SE3d SE3d::FromMatrix3x4(const Matrix34d& m) {
  return SE3d(Eigen::Matrix3d(m.leftCols<3>()), Eigen::Vector3d(m.col(3)));
}

// Exp(upsilon, omega) = (Exp(omega), Jl(omega) upsilon).
SE3d SE3d::Exp(const Vector6d& xi) {
  const Eigen::Vector3d upsilon = xi.head<3>(), omega = xi.tail<3>();
  return SE3d(ExpSO3(omega), LeftJacobianSO3(omega) * upsilon);
}

Vector6d SE3d::Log() const {
  const Eigen::Vector3d omega = LogSO3(q_);
  Vector6d xi;
  xi << LeftJacobianInverseSO3(omega) * t_, omega;
  return xi;
}

Eigen::Matrix4d SE3d::HatSE3(const Vector6d& xi) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = Hat(xi.tail<3>());
  m.topRightCorner<3, 1>() = xi.head<3>();
  return m;
}

Eigen::Matrix4d SE3d::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation();
  m.topRightCorner<3, 1>() = t_;
  return m;
}

Matrix34d SE3d::matrix3x4() const {
  Matrix34d m;
  m << rotation(), t_;
  return m;
}

SE3d SE3d::inverse() const {
  const Eigen::Quaterniond qi = q_.conjugate();
  return SE3d(qi, -(qi * t_));
}

SE3d SE3d::operator*(const SE3d& other) const {
  return SE3d(q_ * other.q_, q_ * other.t_ + t_);
}

Matrix6d SE3d::Adj() const {
  const Eigen::Matrix3d R = rotation();
  Matrix6d adj;
  adj << R, Hat(t_) * R, Eigen::Matrix3d::Zero(), R;
  return adj;
}

Eigen::Matrix<double, 3, 6> SE3d::ActionJacobianLeft(const Eigen::Vector3d& p) const {
  Eigen::Matrix<double, 3, 6> J;
  J << Eigen::Matrix3d::Identity(), -Hat(*this * p);
  return J;
}

// Jl(xi) = [Jl(omega)  Q(upsilon, omega); 0  Jl(omega)].
Matrix6d SE3d::LeftJacobian(const Vector6d& xi) {
  const Eigen::Vector3d upsilon = xi.head<3>(), omega = xi.tail<3>();
  const Eigen::Matrix3d J = LeftJacobianSO3(omega);
  Matrix6d out;
  out << J, QMatrix(upsilon, omega), Eigen::Matrix3d::Zero(), J;
  return out;
}

// Block inverse of an upper block-triangular matrix: [Ji  -Ji Q Ji; 0  Ji].
Matrix6d SE3d::LeftJacobianInverse(const Vector6d& xi) {
  const Eigen::Vector3d upsilon = xi.head<3>(), omega = xi.tail<3>();
  const Eigen::Matrix3d Ji = LeftJacobianInverseSO3(omega);
  Matrix6d out;
  out << Ji, -Ji * QMatrix(upsilon, omega) * Ji, Eigen::Matrix3d::Zero(), Ji;
  return out;
}

// ---------------------------------------------------------------------------------------------------- Sim(3)

Sim3d::Sim3d(double scale, const Eigen::Quaterniond& q, const Eigen::Vector3d& t)
    : s_(scale), q_(q.normalized()), t_(t) {
  ATTSLAM_CHECK(scale > 0.0);
}

// Exp(upsilon, omega, sigma) = (e^sigma, Exp(omega), W(omega, sigma) upsilon).
Sim3d Sim3d::Exp(const Vector7d& zeta) {
  const Eigen::Vector3d upsilon = zeta.head<3>(), omega = zeta.segment<3>(3);
  const double sigma = zeta(6);
  return Sim3d(std::exp(sigma), ExpSO3(omega), Sim3W(omega, sigma) * upsilon);
}

// W is invertible wherever (sigma, |omega|) != (0, 2 pi k), k != 0; LogSO3 keeps |omega| <= pi.
Vector7d Sim3d::Log() const {
  const Eigen::Vector3d omega = LogSO3(q_);
  const double sigma = std::log(s_);
  const Eigen::Matrix3d W = Sim3W(omega, sigma);
  Vector7d zeta;
  zeta << W.partialPivLu().solve(t_), omega, sigma;
  return zeta;
}

Eigen::Matrix4d Sim3d::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = s_ * rotation();
  m.topRightCorner<3, 1>() = t_;
  return m;
}

// p = s R p' + t  <=>  p' = (1/s) R^T (p - t).
Sim3d Sim3d::inverse() const {
  const Eigen::Quaterniond qi = q_.conjugate();
  const double si = 1.0 / s_;
  return Sim3d(si, qi, -si * (qi * t_));
}

Sim3d Sim3d::operator*(const Sim3d& other) const {
  return Sim3d(s_ * other.s_, q_ * other.q_, s_ * (q_ * other.t_) + t_);
}

SE3d Sim3d::operator*(const SE3d& T) const {
  return SE3d(q_ * T.unit_quaternion(), s_ * (q_ * T.translation()) + t_);
}

// S = [sR t; 0 1] acting on hat(zeta) = [[omega]x + sigma I, upsilon; 0 0]: the rotation and sigma parts
// conjugate to R omega and sigma, and the translation part to s R upsilon + [t]x R omega - sigma t.
Matrix7d Sim3d::Adj() const {
  const Eigen::Matrix3d R = rotation();
  Matrix7d adj = Matrix7d::Zero();
  adj.block<3, 3>(0, 0) = s_ * R;
  adj.block<3, 3>(0, 3) = Hat(t_) * R;
  adj.block<3, 1>(0, 6) = -t_;
  adj.block<3, 3>(3, 3) = R;
  adj(6, 6) = 1.0;
  return adj;
}

}  // namespace attslam
