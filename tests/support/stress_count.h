// Iteration counts of the two-thread stress tests: the full count in ordinary builds (where the 50x flakiness
// check, `ctest -L stress --repeat until-fail:50`, runs them), a twentieth under ThreadSanitizer. TSan checks every
// access of every iteration, so a race shows within the first thousands of iterations; the full count there took
// minutes per test (SpscQueue's 1M messages: 380 s) for no more coverage.
#pragma once

#include <cstdint>

namespace attslam::testing {

#if defined(__SANITIZE_THREAD__)
inline constexpr bool kThreadSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
inline constexpr bool kThreadSanitizer = true;
#else
inline constexpr bool kThreadSanitizer = false;
#endif
#else
inline constexpr bool kThreadSanitizer = false;
#endif

constexpr std::uint64_t StressCount(std::uint64_t full) {
  return kThreadSanitizer ? full / 20 : full;
}

}  // namespace attslam::testing
