// The two residual types of kernels/ba with their analytic Jacobians (conventions: kernels/ba/problem.h).
//
// Both are  p = R X + t  followed by a projection; writing A = dr/dp (2x3) with rows a_0, a_1:
//   dr/dX = A R
//   kPinhole, left SE(3) perturbation:  dp/d(upsilon, omega) = [I  -[p]x]     ->  row i = [a_i,  p x a_i]
//   kBal, R <- Exp(omega) R, t += upsilon: dp/d(upsilon, omega) = [I  -[RX]x] ->  row i = [a_i, RX x a_i]
// using a' (-[v]x) = (v x a)'. tests/kernels/ba check every block against central differences of Plus().
// LinearizeScaled is what the solver runs (weighted, row-major, no temporaries); Linearize wraps it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "kernels/ba/problem.h"
#include "kernels/ba/rotation.h"

namespace attslam::kernels::ba {

// A camera as the solver holds it: the rotation both as quaternion (updated) and matrix (used).
struct CameraState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  std::array<double, 4> k{};  // intrinsics, as in Camera

  static CameraState From(const Camera& c) {
    CameraState s;
    s.q = c.q_c_w.normalized();
    s.R = s.q.toRotationMatrix();
    s.t = c.t_c_w;
    s.k = c.intrinsics;
    return s;
  }
  void WriteTo(Camera* c) const {
    c->q_c_w = q;
    c->t_c_w = t;
    c->intrinsics = k;
  }
};

struct PinholeModel {
  static constexpr int kCamDim = 6;
  using CameraJacobian = Eigen::Matrix<double, 2, kCamDim>;
  using PointJacobian = Eigen::Matrix<double, 2, 3>;

  // r = (fx x/z + cx, fy y/z + cy) - uv; returns the depth z (> 0 in front of the camera).
  static double Residual(const CameraState& c, const Eigen::Vector3d& X, const Eigen::Vector2d& uv,
                         Eigen::Vector2d* r) {
    const Eigen::Vector3d p = c.R * X + c.t;
    const double iz = 1.0 / p.z();
    *r = Eigen::Vector2d(c.k[0] * p.x() * iz + c.k[2] - uv.x(), c.k[1] * p.y() * iz + c.k[3] - uv.y());
    return p.z();
  }

  // Residual and Jacobians scaled by sw = weight(r) (the square root of the observation's IRLS weight, chosen from
  // its residual), written row-major: jc 2 x 6 (may be null: fixed camera), jp 2 x 3 (null: fixed point); r is
  // the unscaled residual. Returns the depth z.
  //   A = sw [fx/z  0  -fx x/z^2 ;  0  fy/z  -fy y/z^2],  jc row i = [a_i, p x a_i],  jp = A R
  template <class Weight>
  static double LinearizeScaled(const CameraState& c, const Eigen::Vector3d& X, const Eigen::Vector2d& uv,
                                const Weight& weight, Eigen::Vector2d* r, double* jc, double* jp) {
    const Eigen::Vector3d p = c.R * X + c.t;
    const double iz = 1.0 / p.z();
    const double xz = p.x() * iz, yz = p.y() * iz;
    *r = Eigen::Vector2d(c.k[0] * xz + c.k[2] - uv.x(), c.k[1] * yz + c.k[3] - uv.y());
    const double sw = weight(*r);
    const double a00 = sw * c.k[0] * iz, a02 = -a00 * xz;  // a01 = a10 = 0
    const double a11 = sw * c.k[1] * iz, a12 = -a11 * yz;
    if (jc != nullptr) {
      // p x (a00, 0, a02) and p x (0, a11, a12)
      jc[0] = a00, jc[1] = 0.0, jc[2] = a02;
      jc[3] = p.y() * a02, jc[4] = p.z() * a00 - p.x() * a02, jc[5] = -p.y() * a00;
      jc[6] = 0.0, jc[7] = a11, jc[8] = a12;
      jc[9] = p.y() * a12 - p.z() * a11, jc[10] = -p.x() * a12, jc[11] = p.x() * a11;
    }
    if (jp != nullptr) {
      for (int k = 0; k < 3; ++k) {
        jp[k] = a00 * c.R(0, k) + a02 * c.R(2, k);
        jp[3 + k] = a11 * c.R(1, k) + a12 * c.R(2, k);
      }
    }
    return p.z();
  }

  // Unit weight, Eigen outputs (tests, the pose optimiser); jc / jp may be null.
  static double Linearize(const CameraState& c, const Eigen::Vector3d& X, const Eigen::Vector2d& uv, Eigen::Vector2d* r,
                          CameraJacobian* jc, PointJacobian* jp) {
    Eigen::Matrix<double, 2, kCamDim, Eigen::RowMajor> jc_rm;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jp_rm;
    const double z = LinearizeScaled(
        c, X, uv, [](const Eigen::Vector2d&) { return 1.0; }, r, jc != nullptr ? jc_rm.data() : nullptr,
        jp != nullptr ? jp_rm.data() : nullptr);
    if (jc != nullptr) *jc = jc_rm;
    if (jp != nullptr) *jp = jp_rm;
    return z;
  }

  static double Depth(const CameraState& c, const Eigen::Vector3d& X) { return (c.R * X + c.t).z(); }

  // T_c_w <- Exp(delta) T_c_w; intrinsics stay.
  static void Plus(const CameraState& c, const double* delta, CameraState* out) {
    *out = c;
    LeftUpdateSE3(delta, &out->q, &out->t);
    out->R = out->q.toRotationMatrix();
  }
};

struct BalModel {
  static constexpr int kCamDim = 9;
  using CameraJacobian = Eigen::Matrix<double, 2, kCamDim>;
  using PointJacobian = Eigen::Matrix<double, 2, 3>;

  // q = -p.xy / p.z, n = |q|^2, d = 1 + k1 n + k2 n^2, r = f d q - uv; returns the depth -p.z.
  static double Residual(const CameraState& c, const Eigen::Vector3d& X, const Eigen::Vector2d& uv,
                         Eigen::Vector2d* r) {
    const Eigen::Vector3d p = c.R * X + c.t;
    const Eigen::Vector2d q = -p.head<2>() / p.z();
    const double n = q.squaredNorm();
    const double d = 1.0 + n * (c.k[1] + c.k[2] * n);
    *r = c.k[0] * d * q - uv;
    return -p.z();
  }

  // dq/dp = -1/z [I | q],  dr/dq = f (d I + e q q') with e = 2 (k1 + 2 k2 n),  A = sw dr/dq dq/dp;
  // jc row i = [a_i, RX x a_i, sw d q_i, sw f n q_i, sw f n^2 q_i],  jp = A R. Layout and weight as for the pinhole.
  template <class Weight>
  static double LinearizeScaled(const CameraState& c, const Eigen::Vector3d& X, const Eigen::Vector2d& uv,
                                const Weight& weight, Eigen::Vector2d* r, double* jc, double* jp) {
    const Eigen::Vector3d rx = c.R * X;
    const Eigen::Vector3d p = rx + c.t;
    const double iz = 1.0 / p.z();
    const double qx = -p.x() * iz, qy = -p.y() * iz;
    const double n = qx * qx + qy * qy;
    const double f = c.k[0], k1 = c.k[1], k2 = c.k[2];
    const double d = 1.0 + n * (k1 + k2 * n);
    *r = Eigen::Vector2d(f * d * qx - uv.x(), f * d * qy - uv.y());
    const double sw = weight(*r);
    const double e = 2.0 * (k1 + 2.0 * k2 * n);
    const double s = -sw * f * iz;  // B = f (d I + e q q'), A = -sw iz B [I | q]
    const double b00 = s * (d + e * qx * qx), b01 = s * e * qx * qy, b11 = s * (d + e * qy * qy);
    const double a[2][3] = {{b00, b01, b00 * qx + b01 * qy}, {b01, b11, b01 * qx + b11 * qy}};
    if (jc != nullptr) {
      for (int i = 0; i < 2; ++i) {
        double* row = jc + 9 * i;
        const double qi = i == 0 ? qx : qy;
        row[0] = a[i][0], row[1] = a[i][1], row[2] = a[i][2];
        row[3] = rx.y() * a[i][2] - rx.z() * a[i][1];
        row[4] = rx.z() * a[i][0] - rx.x() * a[i][2];
        row[5] = rx.x() * a[i][1] - rx.y() * a[i][0];
        row[6] = sw * d * qi;
        row[7] = sw * f * n * qi;
        row[8] = sw * f * n * n * qi;
      }
    }
    if (jp != nullptr) {
      for (int i = 0; i < 2; ++i) {
        for (int k = 0; k < 3; ++k) jp[3 * i + k] = a[i][0] * c.R(0, k) + a[i][1] * c.R(1, k) + a[i][2] * c.R(2, k);
      }
    }
    return -p.z();
  }

  static double Linearize(const CameraState& c, const Eigen::Vector3d& X, const Eigen::Vector2d& uv, Eigen::Vector2d* r,
                          CameraJacobian* jc, PointJacobian* jp) {
    Eigen::Matrix<double, 2, kCamDim, Eigen::RowMajor> jc_rm;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jp_rm;
    const double z = LinearizeScaled(
        c, X, uv, [](const Eigen::Vector2d&) { return 1.0; }, r, jc != nullptr ? jc_rm.data() : nullptr,
        jp != nullptr ? jp_rm.data() : nullptr);
    if (jc != nullptr) *jc = jc_rm;
    if (jp != nullptr) *jp = jp_rm;
    return z;
  }

  static double Depth(const CameraState& c, const Eigen::Vector3d& X) { return -(c.R * X + c.t).z(); }

  // R <- Exp(omega) R, t <- t + upsilon, (f, k1, k2) += delta[6..8].
  static void Plus(const CameraState& c, const double* delta, CameraState* out) {
    *out = c;
    out->q = (ExpSO3(Eigen::Vector3d(delta[3], delta[4], delta[5])) * c.q).normalized();
    out->R = out->q.toRotationMatrix();
    out->t += Eigen::Vector3d(delta[0], delta[1], delta[2]);
    for (int i = 0; i < 3; ++i) out->k[i] += delta[6 + i];
  }
};

}  // namespace attslam::kernels::ba
