// Wall-clock milliseconds for per-stage timings (steady clock: never jumps with the system time).
#pragma once

#include <chrono>

namespace attslam {

using SteadyClock = std::chrono::steady_clock;

inline double MsSince(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

}  // namespace attslam
