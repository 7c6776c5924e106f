#include "runtime/core/options.h"

#include <charconv>
#include <cmath>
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

std::string_view EntropyModeName(EntropyMode mode) {
  switch (mode) {
    case EntropyMode::kOff: return "off";
    case EntropyMode::kVeto: return "veto";
    case EntropyMode::kTrigger: return "trigger";
    case EntropyMode::kBoth: return "both";
  }
  return "off";
}

std::optional<EntropyMode> ParseEntropyMode(std::string_view name) {
  for (const EntropyMode m : {EntropyMode::kOff, EntropyMode::kVeto, EntropyMode::kTrigger, EntropyMode::kBoth}) {
    if (name == EntropyModeName(m)) return m;
  }
  return std::nullopt;
}

Status EntropyKeyFrameOptions::Validate() const {
  // alpha is a ratio of two (normally negative) entropies: positive, 1 at the first frame after a keyframe, and
  // below 0 only when the current pose is so uncertain that its entropy turned positive. A threshold <= 0 would
  // never veto anything that matters; NaN or infinity is a typo.
  if (!(std::isfinite(threshold) && threshold > 0.0)) {
    return Status::InvalidArgument("Entropy.threshold: expected a finite number > 0 (the paper: 0.9), got " +
                                   Num(threshold));
  }
  return Status::Ok();
}

}  // namespace attslam
