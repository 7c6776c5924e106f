// Numbers in messages: printf's %g, six significant digits in the shortest form ("1", "-0.1", "1e+06", "nan"),
// so an error says what it found in the way a person typed it.
#pragma once

#include <cstdio>
#include <string>

namespace attslam {

inline std::string MessageNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

}  // namespace attslam
