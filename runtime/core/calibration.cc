#include "runtime/core/calibration.h"

#include <charconv>
#include <cmath>
#include <string>

namespace attslam {
namespace {

// Shortest round-trip form: -1 -> "-1", 0.9 -> "0.9".
std::string Num(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

Status Bad(std::string_view field, std::string_view expected, double got) {
  return Status::InvalidArgument("camera." + std::string(field) + ": must be " + std::string(expected) + ", got " +
                                 Num(got));
}

}  // namespace

std::string_view CameraModelName(CameraModelType model) {
  switch (model) {
    case CameraModelType::kPinholeRadtan:
      return "pinhole-radtan";
    case CameraModelType::kEquidistant:
      return "equidistant";
  }
  return "unknown";
}

Status CameraCalibration::Validate() const {
  if (!(width > 0)) return Bad("width", "> 0", width);
  if (!(height > 0)) return Bad("height", "> 0", height);
  // !(x > 0) also rejects NaN; the upper bounds reject +inf.
  if (!(fx > 0) || !std::isfinite(fx)) return Bad("fx", "> 0 and finite", fx);
  if (!(fy > 0) || !std::isfinite(fy)) return Bad("fy", "> 0 and finite", fy);
  if (!(cx >= 0 && cx <= width)) return Bad("cx", "in [0, width = " + std::to_string(width) + "]", cx);
  if (!(cy >= 0 && cy <= height)) return Bad("cy", "in [0, height = " + std::to_string(height) + "]", cy);
  static constexpr std::string_view kRadtanNames[4] = {"k1", "k2", "p1", "p2"};
  static constexpr std::string_view kEquidistantNames[4] = {"k1", "k2", "k3", "k4"};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(distortion[i])) {
      const std::string_view name = model == CameraModelType::kEquidistant ? kEquidistantNames[i] : kRadtanNames[i];
      return Bad(name, "finite (distortion[" + std::to_string(i) + "])", distortion[i]);
    }
  }
  if (!(rate_hz >= 0) || !std::isfinite(rate_hz)) return Bad("rate_hz", ">= 0 and finite", rate_hz);
  if (!T_b_c.translation().allFinite() || !T_b_c.unit_quaternion().coeffs().allFinite()) {
    return Status::InvalidArgument("camera.T_b_c: must be finite");
  }
  return Status::Ok();
}

CameraCalibration EurocCam0Calibration() {
  CameraCalibration c;
  c.model = CameraModelType::kPinholeRadtan;
  c.width = 752;
  c.height = 480;
  c.fx = 458.654;
  c.fy = 457.296;
  c.cx = 367.215;
  c.cy = 248.375;
  c.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  c.rate_hz = 20.0;
  Eigen::Matrix4d T_BS;
  T_BS << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,  //
      0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,          //
      -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,      //
      0.0, 0.0, 0.0, 1.0;
  c.T_b_c = SE3d::FromMatrix(T_BS);
  return c;
}

}  // namespace attslam
