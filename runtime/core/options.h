// Typed options with defaults and validation (Ceres' Options::IsValid style): files are parsed only at the edge
// (runtime/io), modules take these plain structs, and Validate() rejects a bad setting up front with a message
// naming the field as it appears in settings files.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "kernels/common/status.h"

namespace attslam {

// ORB extractor settings, ORB-SLAM2 names in comments (ORBextractor.*).
struct OrbOptions {
  int features = 1000;        // nFeatures
  double scale_factor = 1.2;  // scaleFactor, > 1
  int levels = 8;             // nLevels, 1..16
  int ini_fast = 20;          // iniThFAST, FAST threshold tried first in each cell
  int min_fast = 7;           // minThFAST, used where a cell has no corner at ini_fast; < ini_fast

  Status Validate() const;
};

// Attention-SLAM's entropy-ratio keyframe criterion (tracking/entropy_criterion.h), Entropy.* in settings files.
//   off      ORB-SLAM's rules alone (the baseline)
//   veto     alpha > threshold blocks a keyframe ORB-SLAM's rules want (the paper's use)
//   trigger  alpha < threshold adds a keyframe ORB-SLAM's rules do not want, where one may be inserted
//   both     veto and trigger
enum class EntropyMode { kOff, kVeto, kTrigger, kBoth };
std::string_view EntropyModeName(EntropyMode mode);           // "off", "veto", "trigger", "both"
std::optional<EntropyMode> ParseEntropyMode(std::string_view name);  // exact names only

struct EntropyKeyFrameOptions {
  EntropyMode mode = EntropyMode::kOff;
  double threshold = 0.9;  // Entropy.threshold: the paper's 0.9; finite and > 0
  bool vetoes() const { return mode == EntropyMode::kVeto || mode == EntropyMode::kBoth; }
  bool triggers() const { return mode == EntropyMode::kTrigger || mode == EntropyMode::kBoth; }
  Status Validate() const;
};

// Entropy.* as a settings file or a command line gives them: each value optional, so one source may set the mode
// and leave the threshold to another. ApplyTo overwrites only what is set.
struct EntropySettings {
  std::optional<EntropyMode> mode;
  std::optional<double> threshold;
  void ApplyTo(EntropyKeyFrameOptions* options) const {
    if (mode) options->mode = *mode;
    if (threshold) options->threshold = *threshold;
  }
};

// Saliency.* as a settings file gives them, each optional. The source stays text here (core knows no saliency
// sources); the run parses it and names the file when it is wrong.
struct SaliencySettings {
  std::optional<std::string> source;  // Saliency.source: none, salnavnet, salnavnet-f32, centre, spectral, maps:DIR
  std::optional<double> floor;        // Saliency.floor: b in w = (p + b) / 255, 0..255
};

}  // namespace attslam
