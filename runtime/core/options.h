// Typed options with defaults and validation (Ceres' Options::IsValid style): files are parsed only at the edge
// (runtime/io), modules take these plain structs, and Validate() rejects a bad setting up front with a message
// naming the field as it appears in settings files.
#pragma once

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

}  // namespace attslam
