#include "runtime/core/camera.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "runtime/core/distortion_models.h"

namespace attslam {

using namespace distortion_models;  // the models are this file's helpers

std::string_view UnprojectStatusName(UnprojectStatus status) {
  switch (status) {
    case UnprojectStatus::kOk:
      return "ok";
    case UnprojectStatus::kOutsideDomain:
      return "outside the valid domain of the camera model";
    case UnprojectStatus::kNotConverged:
      return "undistortion did not converge";
  }
  return "unknown";
}

Camera::Camera(const CameraCalibration& calibration) : calib_(calibration) {
  switch (calib_.model) {
    case CameraModelType::kPinholeRadtan:
      max_r2_ = RadtanMaxR2(calib_.distortion);
      max_angle_ = std::isinf(max_r2_) ? 0.5 * kPi : std::atan(std::sqrt(max_r2_));
      break;
    case CameraModelType::kEquidistant:
      max_angle_ = KbMaxAngle(calib_.distortion);
      max_r2_ = max_angle_ >= 0.5 * kPi ? kInf : std::pow(std::tan(max_angle_), 2);
      break;
  }
}

Result<Camera> Camera::Create(const CameraCalibration& calibration) {
  ATTSLAM_RETURN_IF_ERROR(calibration.Validate());
  return Camera(calibration);
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d K;
  K << calib_.fx, 0.0, calib_.cx, 0.0, calib_.fy, calib_.cy, 0.0, 0.0, 1.0;
  return K;
}

bool Camera::Distort(const Eigen::Vector2d& m, Eigen::Vector2d* md, Eigen::Matrix2d* J_m) const {
  const double r2 = m.squaredNorm();
  if (!(r2 < max_r2_)) return false;
  const Eigen::Vector2d out = calib_.model == CameraModelType::kPinholeRadtan ? RadtanDistort(calib_.distortion, m, J_m)
                                                                              : KbDistort(calib_.distortion, m, J_m);
  if (!out.allFinite()) return false;
  *md = out;
  return true;
}

bool Camera::DistortJacobianParams(const Eigen::Vector2d& m, Eigen::Matrix<double, 2, 4>* J_d) const {
  const double r2 = m.squaredNorm();
  if (!(r2 < max_r2_)) return false;
  const double x = m.x(), y = m.y();
  if (calib_.model == CameraModelType::kPinholeRadtan) {
    (*J_d) << x * r2, x * r2 * r2, 2.0 * x * y, r2 + 2.0 * x * x,  //
        y * r2, y * r2 * r2, r2 + 2.0 * y * y, 2.0 * x * y;
  } else {
    // md = (th / r) (1 + sum k_i th^(2i)) m:  d md / d k_i = th^(2i+1) / r m  (th / r -> 1 at r = 0).
    const double r = std::sqrt(r2);
    const double th = std::atan(r);
    const double th_over_r = r < kNearAxis ? 1.0 - r2 / 3.0 : th / r;
    const double t2 = th * th;
    double pw = t2;
    for (int i = 0; i < 4; ++i, pw *= t2) J_d->col(i) = th_over_r * pw * m;
  }
  return J_d->allFinite();
}

bool Camera::Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 3>* J_p) const {
  const Dist& k = calib_.distortion;
  const double z = p_c.z();
  Eigen::Vector2d md;
  Eigen::Matrix<double, 2, 3> J_md;  // d md / d p_c
  const bool radtan = calib_.model == CameraModelType::kPinholeRadtan;
  const double rho = radtan ? 0.0 : p_c.head<2>().norm();
  if (radtan || (z > 0 && rho < kNearAxis * z)) {
    if (!(z > 0)) return false;
    const double iz = 1.0 / z;
    const Eigen::Vector2d m = p_c.head<2>() * iz;
    Eigen::Matrix2d J_m;
    if (!Distort(m, &md, J_p != nullptr ? &J_m : nullptr)) return false;
    if (J_p != nullptr) {
      Eigen::Matrix<double, 2, 3> dm_dp;
      dm_dp << iz, 0.0, -m.x() * iz, 0.0, iz, -m.y() * iz;
      J_md = J_m * dm_dp;
    }
  } else {
    const double th = std::atan2(rho, z);
    if (!(th < max_angle_) || rho == 0.0) return false;
    md = KbProject3(k, p_c, rho, th, J_p != nullptr ? &J_md : nullptr);
    if (!md.allFinite()) return false;
  }
  *pixel = Eigen::Vector2d(calib_.fx * md.x() + calib_.cx, calib_.fy * md.y() + calib_.cy);
  if (J_p != nullptr) {
    J_p->row(0) = calib_.fx * J_md.row(0);
    J_p->row(1) = calib_.fy * J_md.row(1);
  }
  return true;
}

bool Camera::ProjectJacobianIntrinsics(const Eigen::Vector3d& p_c, Eigen::Matrix<double, 2, 8>* J) const {
  Eigen::Vector2d pixel;
  if (!Project(p_c, &pixel)) return false;
  const Eigen::Vector2d md((pixel.x() - calib_.cx) / calib_.fx, (pixel.y() - calib_.cy) / calib_.fy);
  J->setZero();
  (*J)(0, 0) = md.x();
  (*J)(1, 1) = md.y();
  (*J)(0, 2) = 1.0;
  (*J)(1, 3) = 1.0;
  Eigen::Matrix<double, 2, 4> J_d;
  const double z = p_c.z();
  const double rho = p_c.head<2>().norm();
  if (calib_.model == CameraModelType::kPinholeRadtan || (z > 0 && rho < kNearAxis * z)) {
    if (!DistortJacobianParams(p_c.head<2>() / z, &J_d)) return false;
  } else {
    // d md / d k_i = th^(2i+1) / rho (x, y).
    const double th = std::atan2(rho, z);
    const double t2 = th * th;
    double pw = th;
    for (int i = 0; i < 4; ++i) {
      pw *= t2;
      J_d.col(i) = (pw / rho) * p_c.head<2>();
    }
  }
  J->rightCols<4>().row(0) = calib_.fx * J_d.row(0);
  J->rightCols<4>().row(1) = calib_.fy * J_d.row(1);
  return J->allFinite();
}

// Newton on distort(m) = md (a square system: Gauss-Newton is Newton here), from m = md, with step halving when a
// step does not reduce the residual.
UnprojectStatus Camera::UndistortRadtan(const Eigen::Vector2d& md, Eigen::Vector2d* m_out) const {
  const Dist& k = calib_.distortion;
  const double tol = kUnprojectTolerance * std::max(1.0, md.norm());
  Eigen::Vector2d m = md;
  Eigen::Matrix2d J;
  Eigen::Vector2d res = RadtanDistort(k, m, &J) - md;
  double res_norm = res.norm();
  for (int it = 0;; ++it) {
    if (res_norm < tol) {
      // One more Newton step at quadratic convergence takes the residual from ~tol to rounding; keep it only if
      // it helps.
      const Eigen::Vector2d polished = m - J.inverse() * res;
      if ((RadtanDistort(k, polished, nullptr) - md).norm() < res_norm) m = polished;
      if (!(m.squaredNorm() < max_r2_)) return UnprojectStatus::kOutsideDomain;
      *m_out = m;
      return UnprojectStatus::kOk;
    }
    if (it == kMaxUnprojectIterations) return UnprojectStatus::kNotConverged;
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-300)) return UnprojectStatus::kNotConverged;
    const Eigen::Vector2d step = J.inverse() * res;
    double alpha = 1.0;
    for (int halving = 0; halving < 30; ++halving, alpha *= 0.5) {
      const Eigen::Vector2d trial = m - alpha * step;
      Eigen::Matrix2d J_trial;
      const Eigen::Vector2d res_trial = RadtanDistort(k, trial, &J_trial) - md;
      const double n = res_trial.norm();
      if (n < res_norm || halving == 29) {
        m = trial;
        J = J_trial;
        res = res_trial;
        res_norm = n;
        break;
      }
    }
    if (!std::isfinite(res_norm)) return UnprojectStatus::kNotConverged;
  }
}

// g is increasing on [0, max_angle): Newton kept inside a shrinking bracket, bisecting when a step leaves it.
UnprojectStatus Camera::SolveTheta(double theta_d, double* theta) const {
  const Dist& k = calib_.distortion;
  const double tol = kUnprojectTolerance * std::max(1.0, theta_d);
  double lo = 0.0, hi = max_angle_;
  if (!(theta_d < KbG(k, hi))) return UnprojectStatus::kOutsideDomain;
  double th = theta_d < hi ? theta_d : 0.5 * (lo + hi);
  for (int it = 0; it < 2 * kMaxUnprojectIterations; ++it) {
    const double f = KbG(k, th) - theta_d;
    if (std::abs(f) < tol) {
      const double polished = th - f / KbDg(k, th);  // one more step, as for radtan
      *theta = (polished >= lo && polished <= hi && std::abs(KbG(k, polished) - theta_d) < std::abs(f)) ? polished : th;
      return UnprojectStatus::kOk;
    }
    (f < 0 ? lo : hi) = th;
    const double next = th - f / KbDg(k, th);
    th = (next > lo && next < hi) ? next : 0.5 * (lo + hi);
  }
  return UnprojectStatus::kNotConverged;
}

UnprojectStatus Camera::Unproject(const Eigen::Vector2d& pixel, Eigen::Vector3d* bearing) const {
  const Eigen::Vector2d md((pixel.x() - calib_.cx) / calib_.fx, (pixel.y() - calib_.cy) / calib_.fy);
  if (calib_.model == CameraModelType::kPinholeRadtan) {
    Eigen::Vector2d m;
    const UnprojectStatus st = UndistortRadtan(md, &m);
    if (st == UnprojectStatus::kOk) *bearing = Eigen::Vector3d(m.x(), m.y(), 1.0).normalized();
    return st;
  }
  const double theta_d = md.norm();
  if (theta_d == 0.0) {
    *bearing = Eigen::Vector3d::UnitZ();
    return UnprojectStatus::kOk;
  }
  double th = 0;
  const UnprojectStatus st = SolveTheta(theta_d, &th);
  if (st != UnprojectStatus::kOk) return st;
  const Eigen::Vector2d dir = md / theta_d;
  *bearing = Eigen::Vector3d(std::sin(th) * dir.x(), std::sin(th) * dir.y(), std::cos(th));
  return UnprojectStatus::kOk;
}

UnprojectStatus Camera::UnprojectNormalized(const Eigen::Vector2d& pixel, Eigen::Vector2d* m) const {
  const Eigen::Vector2d md((pixel.x() - calib_.cx) / calib_.fx, (pixel.y() - calib_.cy) / calib_.fy);
  if (calib_.model == CameraModelType::kPinholeRadtan) return UndistortRadtan(md, m);
  const double theta_d = md.norm();
  if (theta_d == 0.0) {
    *m = Eigen::Vector2d::Zero();
    return UnprojectStatus::kOk;
  }
  double th = 0;
  const UnprojectStatus st = SolveTheta(theta_d, &th);
  if (st != UnprojectStatus::kOk) return st;
  if (!(th < 0.5 * kPi)) return UnprojectStatus::kOutsideDomain;
  // m = tan(th) md / theta_d; near the axis tan(th)/theta_d -> 1, with no cancellation on the way there.
  *m = (std::tan(th) / theta_d) * md;
  return m->allFinite() ? UnprojectStatus::kOk : UnprojectStatus::kOutsideDomain;
}

UnprojectStatus Camera::UndistortPoint(const Eigen::Vector2d& pixel, Eigen::Vector2d* undistorted) const {
  Eigen::Vector2d m;
  const UnprojectStatus st = UnprojectNormalized(pixel, &m);
  *undistorted = st == UnprojectStatus::kOk
                     ? Eigen::Vector2d(calib_.fx * m.x() + calib_.cx, calib_.fy * m.y() + calib_.cy)
                     : pixel;
  return st;
}

int Camera::UndistortPoints(std::span<const Eigen::Vector2d> in, std::span<Eigen::Vector2d> out,
                            std::span<UnprojectStatus> status) const {
  ATTSLAM_CHECK(out.size() == in.size());
  ATTSLAM_CHECK(status.empty() || status.size() == in.size());
  int failed = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const UnprojectStatus st = UndistortPoint(in[i], &out[i]);
    if (st != UnprojectStatus::kOk) ++failed;
    if (!status.empty()) status[i] = st;
  }
  return failed;
}

int Camera::UndistortPoints(std::span<const cv::Point2f> in, std::span<cv::Point2f> out,
                            std::span<UnprojectStatus> status) const {
  ATTSLAM_CHECK(out.size() == in.size());
  ATTSLAM_CHECK(status.empty() || status.size() == in.size());
  int failed = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    Eigen::Vector2d u;
    const UnprojectStatus st = UndistortPoint(Eigen::Vector2d(in[i].x, in[i].y), &u);
    if (st != UnprojectStatus::kOk) ++failed;
    out[i] = st == UnprojectStatus::kOk ? cv::Point2f(static_cast<float>(u.x()), static_cast<float>(u.y())) : in[i];
    if (!status.empty()) status[i] = st;
  }
  return failed;
}

Result<ImageBounds> Camera::UndistortedImageBounds() const {
  const double w = calib_.width, h = calib_.height;
  const std::array<Eigen::Vector2d, 4> corners = {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(0, h),
                                                  Eigen::Vector2d(w, h)};
  std::array<Eigen::Vector2d, 4> u;
  for (int i = 0; i < 4; ++i) {
    const UnprojectStatus st = UndistortPoint(corners[i], &u[i]);
    if (st != UnprojectStatus::kOk) {
      return Status::Numerical("image corner (" + std::to_string(static_cast<int>(corners[i].x())) + ", " +
                               std::to_string(static_cast<int>(corners[i].y())) +
                               ") cannot be undistorted: " + std::string(UnprojectStatusName(st)));
    }
  }
  ImageBounds b;
  b.min_x = std::min(u[0].x(), u[2].x());
  b.max_x = std::max(u[1].x(), u[3].x());
  b.min_y = std::min(u[0].y(), u[1].y());
  b.max_y = std::max(u[2].y(), u[3].y());
  return b;
}

}  // namespace attslam
