// Camera models: pinhole + radial-tangential (EuRoC, OpenCV's k1 k2 p1 p2) and Kannala-Brandt equidistant
// (TUM-VI, OpenCV's cv::fisheye with k1..k4).
//
// One concrete class with a switch on the model inside each call: no virtual call per point, and the switch is
// perfectly predicted on a hot loop since a camera never changes model.
//
// Coordinates:
//   p_c      a point in the camera frame (z along the optical axis).
//   m        undistorted normalised coordinates (x/z, y/z).
//   md       distorted normalised coordinates: pixel = (fx md.x + cx, fy md.y + cy).
//   radtan:       r^2 = |m|^2,  md = m (1 + k1 r^2 + k2 r^4) + (2 p1 x y + p2 (r^2 + 2 x^2), p1 (r^2 + 2 y^2) + 2 p2 x
//   y). equidistant:  th = angle between p_c and the optical axis, md = g(th) (x, y) / |(x, y)|,
//                 g(th) = th (1 + k1 th^2 + k2 th^4 + k3 th^6 + k4 th^8); th may exceed 90 degrees.
//
// Valid domain: where the model is injective, so that every pixel has one ray.
//   radtan:       z > 0 and r^2 < max_r2(), the first zero of the radial derivative 1 + 3 k1 r^2 + 5 k2 r^4.
//   equidistant:  th < max_angle(), the first zero of g'(th) or pi.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core/types.hpp>
#include <span>

#include "kernels/common/status.h"
#include "runtime/core/calibration.h"

namespace attslam {

// Why a pixel has no ray (or no undistorted pixel).
enum class UnprojectStatus : std::uint8_t {
  kOk = 0,
  kOutsideDomain,  // no ray in the valid domain, or (normalised / undistorted output) not in front of the camera
  kNotConverged,   // the inversion of the distortion did not reach its tolerance
};

std::string_view UnprojectStatusName(UnprojectStatus status);

// Undistorted pixel bounds of the image, as ORB-SLAM's ComputeImageBounds (undistorted corners).
struct ImageBounds {
  double min_x = 0, max_x = 0, min_y = 0, max_y = 0;
};

class Camera {
 public:
  // Inverting the distortion stops when |distort(m) - md| < kUnprojectTolerance * max(1, |md|) (normalised units),
  // or fails after kMaxUnprojectIterations.
  static constexpr double kUnprojectTolerance = 1e-12;
  static constexpr int kMaxUnprojectIterations = 50;

  // Validates the calibration (CameraCalibration::Validate) and computes the valid domain.
  static Result<Camera> Create(const CameraCalibration& calibration);

  const CameraCalibration& calibration() const { return calib_; }
  CameraModelType model() const { return calib_.model; }
  int width() const { return calib_.width; }
  int height() const { return calib_.height; }
  double fx() const { return calib_.fx; }
  double fy() const { return calib_.fy; }
  double cx() const { return calib_.cx; }
  double cy() const { return calib_.cy; }
  Eigen::Matrix3d K() const;
  double max_r2() const { return max_r2_; }        // radtan domain (may be +inf)
  double max_angle() const { return max_angle_; }  // equidistant domain, radians, <= pi

  // Distorted pixel of p_c, and optionally d pixel / d p_c (2x3). False (outputs untouched) when p_c is outside
  // the valid domain (behind the camera for radtan, beyond max_angle() for equidistant) or the result is not
  // finite. The image bounds are not checked: see InImage.
  bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 3>* J_p = nullptr) const;
  // d pixel / d (fx, fy, cx, cy, d0, d1, d2, d3), with d = calibration().distortion. False where Project is.
  bool ProjectJacobianIntrinsics(const Eigen::Vector3d& p_c, Eigen::Matrix<double, 2, 8>* J) const;

  bool InImage(const Eigen::Vector2d& pixel, double border = 0.0) const {
    return pixel.x() >= border && pixel.y() >= border && pixel.x() <= calib_.width - 1 - border &&
           pixel.y() <= calib_.height - 1 - border;
  }

  // Distortion in normalised coordinates, m -> md, with d md / d m (2x2). Equidistant: m is a point in front
  // (th < 90 degrees). False outside the valid domain.
  bool Distort(const Eigen::Vector2d& m, Eigen::Vector2d* md, Eigen::Matrix2d* J_m = nullptr) const;
  // d md / d (d0, d1, d2, d3) at m. False outside the valid domain.
  bool DistortJacobianParams(const Eigen::Vector2d& m, Eigen::Matrix<double, 2, 4>* J_d) const;

  // Unit bearing of a distorted pixel (equidistant: may point behind the image plane).
  UnprojectStatus Unproject(const Eigen::Vector2d& pixel, Eigen::Vector3d* bearing) const;
  // Undistorted normalised coordinates (x/z, y/z) of a distorted pixel; kOutsideDomain for rays at or beyond
  // 90 degrees (equidistant).
  UnprojectStatus UnprojectNormalized(const Eigen::Vector2d& pixel, Eigen::Vector2d* m) const;

  // Distorted pixel -> pixel of the same K without distortion (as ORB-SLAM undistorts keypoints, and as
  // cv::undistortPoints with P = K). On failure the output is the input pixel.
  UnprojectStatus UndistortPoint(const Eigen::Vector2d& pixel, Eigen::Vector2d* undistorted) const;
  // Batch versions: out[i] from in[i] (out.size() == in.size(); status empty or of the same size, filled per
  // point). Returns how many points failed; their outputs are their inputs.
  int UndistortPoints(std::span<const Eigen::Vector2d> in, std::span<Eigen::Vector2d> out,
                      std::span<UnprojectStatus> status = {}) const;
  int UndistortPoints(std::span<const cv::Point2f> in, std::span<cv::Point2f> out,
                      std::span<UnprojectStatus> status = {}) const;

  // Bounds of the undistorted image corners: min_x from the left corners, max_x from the right ones, and so on.
  // Fails (naming the corner) when a corner cannot be undistorted, e.g. a fisheye corner beyond 90 degrees.
  Result<ImageBounds> UndistortedImageBounds() const;

 private:
  explicit Camera(const CameraCalibration& calibration);

  // Solves distort(m) = md for m (radtan); m starts at md.
  UnprojectStatus UndistortRadtan(const Eigen::Vector2d& md, Eigen::Vector2d* m) const;
  // Solves g(th) = theta_d for th in [0, max_angle()) (equidistant).
  UnprojectStatus SolveTheta(double theta_d, double* theta) const;

  CameraCalibration calib_;
  double max_r2_ = 0;
  double max_angle_ = 0;
};

}  // namespace attslam
