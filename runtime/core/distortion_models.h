// The distortion models behind Camera (camera.h), as inline functions of the normalised image point: radial-
// tangential (EuRoC's pinhole cameras) and Kannala-Brandt equidistant (TUM-VI's fisheye), each with its Jacobian and
// the bound of the domain where it is invertible. Internal to runtime/core: Camera is the interface.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>

namespace attslam::distortion_models {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Equidistant: below this ratio |(x, y)| / z the angle is so small that the pinhole form through m = (x/z, y/z)
// with the series of the distortion is exact to double precision, and the 3D form would divide by ~0.
constexpr double kNearAxis = 1e-7;

using Dist = std::array<double, 4>;

// ------------------------------------------------------------------------------------------- radial-tangential

struct RadtanTerms {
  double r2, radial, dradial;  // 1 + k1 r^2 + k2 r^4 and its derivative with respect to r^2
};

inline RadtanTerms Radtan(const Dist& k, const Eigen::Vector2d& m) {
  const double r2 = m.squaredNorm();
  return {r2, 1.0 + r2 * (k[0] + r2 * k[1]), k[0] + 2.0 * k[1] * r2};
}

inline Eigen::Vector2d RadtanDistort(const Dist& k, const Eigen::Vector2d& m, Eigen::Matrix2d* J) {
  const double x = m.x(), y = m.y(), p1 = k[2], p2 = k[3];
  const RadtanTerms t = Radtan(k, m);
  const Eigen::Vector2d md(x * t.radial + 2.0 * p1 * x * y + p2 * (t.r2 + 2.0 * x * x),
                           y * t.radial + p1 * (t.r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
  if (J != nullptr) {
    const double cross = 2.0 * x * y * t.dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J) << t.radial + 2.0 * x * x * t.dradial + 2.0 * p1 * y + 6.0 * p2 * x, cross,  //
        cross, t.radial + 2.0 * y * y * t.dradial + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return md;
}

// Smallest positive root of 1 + 3 k1 u + 5 k2 u^2 (u = r^2), +inf when there is none.
inline double RadtanMaxR2(const Dist& k) {
  const double a = 5.0 * k[1], b = 3.0 * k[0], c = 1.0;
  double best = kInf;
  auto consider = [&best](double u) {
    if (u > 0 && u < best) best = u;
  };
  if (a == 0.0) {
    if (b != 0.0) consider(-c / b);
    return best;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0) return best;
  // Numerically stable pair of roots: q = -(b + sign(b) sqrt(disc)) / 2, u = q / a and c / q.
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  consider(q / a);
  if (q != 0.0) consider(c / q);
  return best;
}

// --------------------------------------------------------------------------------------------- equidistant

// g(th) = th (1 + k1 th^2 + k2 th^4 + k3 th^6 + k4 th^8) and g'(th).
inline double KbG(const Dist& k, double th) {
  const double t2 = th * th;
  return th * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}
inline double KbDg(const Dist& k, double th) {
  const double t2 = th * th;
  return 1.0 + t2 * (3.0 * k[0] + t2 * (5.0 * k[1] + t2 * (7.0 * k[2] + t2 * 9.0 * k[3])));
}

// First zero of g' in (0, pi], else pi: a scan fine enough for the few sign changes a quartic in th^2 has, then
// bisection to full precision.
inline double KbMaxAngle(const Dist& k) {
  constexpr int kSteps = 4096;
  double prev = 0.0;
  for (int i = 1; i <= kSteps; ++i) {
    const double th = kPi * i / kSteps;
    if (KbDg(k, th) <= 0.0) {
      double lo = prev, hi = th;
      for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        (KbDg(k, mid) > 0.0 ? lo : hi) = mid;
      }
      return lo;
    }
    prev = th;
  }
  return kPi;
}

// Equidistant distortion in normalised coordinates (front hemisphere): md = s(r) m, s = g(atan r) / r,
// J = s I + (s'(r) / r) m m^T. Near r = 0, s = 1 + (k1 - 1/3) r^2 + O(r^4).
inline Eigen::Vector2d KbDistort(const Dist& k, const Eigen::Vector2d& m, Eigen::Matrix2d* J) {
  const double r2 = m.squaredNorm();
  const double r = std::sqrt(r2);
  double s, ds_over_r;
  if (r < kNearAxis) {
    s = 1.0 + (k[0] - 1.0 / 3.0) * r2;
    ds_over_r = 2.0 * (k[0] - 1.0 / 3.0);
  } else {
    const double th = std::atan(r);
    const double g = KbG(k, th);
    s = g / r;
    ds_over_r = (KbDg(k, th) * r / (1.0 + r2) - g) / (r2 * r);
  }
  if (J != nullptr) *J = s * Eigen::Matrix2d::Identity() + ds_over_r * m * m.transpose();
  return s * m;
}

// Equidistant projection of a 3D point away from the axis: th = atan2(rho, z), md = (g(th) / rho) (x, y).
//   d md / d(x, y) = s I + (x, y)(x, y)^T (g' z / (rho^2 n^2) - g / rho^3),   d md / dz = -(x, y) g' / n^2,
// with n^2 = rho^2 + z^2 (from d th / d rho = z / n^2 and d th / dz = -rho / n^2).
inline Eigen::Vector2d KbProject3(const Dist& k, const Eigen::Vector3d& p, double rho, double th,
                                  Eigen::Matrix<double, 2, 3>* J) {
  const double g = KbG(k, th);
  const Eigen::Vector2d xy = p.head<2>();
  if (J != nullptr) {
    const double rho2 = rho * rho;
    const double n2 = rho2 + p.z() * p.z();
    const double dg = KbDg(k, th);
    J->leftCols<2>() =
        (g / rho) * Eigen::Matrix2d::Identity() + (dg * p.z() / (rho2 * n2) - g / (rho2 * rho)) * xy * xy.transpose();
    J->col(2) = -xy * (dg / n2);
  }
  return (g / rho) * xy;
}

}  // namespace attslam::distortion_models
