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

}  // namespace attslam
