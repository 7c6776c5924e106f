#include "runtime/core/options.h"

#include <charconv>
#include <string>

namespace attslam {
namespace {

// Shortest round-trip form: 0.9 -> "0.9", 300 -> "300".
std::string Num(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

Status Bad(std::string_view field, std::string_view expected, double got) {
  return Status::InvalidArgument("ORBextractor." + std::string(field) + ": must be " + std::string(expected) +
                                 ", got " + Num(got));
}

}  // namespace

Status OrbOptions::Validate() const {
  if (!(features > 0)) return Bad("nFeatures", "> 0", features);
  // A factor of 1 gives identical levels; beyond 4 an 8-level pyramid shrinks the image below a FAST window.
  if (!(scale_factor > 1.0)) return Bad("scaleFactor", "> 1", scale_factor);
  if (!(scale_factor <= 4.0)) return Bad("scaleFactor", "<= 4", scale_factor);
  if (!(levels >= 1 && levels <= 16)) return Bad("nLevels", "in [1, 16]", levels);
  // FAST thresholds are intensity differences of 8-bit pixels.
  if (!(ini_fast > 0 && ini_fast <= 255)) return Bad("iniThFAST", "in [1, 255]", ini_fast);
  if (!(min_fast > 0)) return Bad("minThFAST", "> 0", min_fast);
  if (!(min_fast < ini_fast)) {
    return Bad("minThFAST", "< ORBextractor.iniThFAST (" + std::to_string(ini_fast) + ")", min_fast);
  }
  return Status::Ok();
}

}  // namespace attslam
