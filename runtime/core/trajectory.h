// Time-stamped poses: what readers return, evaluators compare and writers store.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/core/lie.h"

namespace attslam {

// Timestamps are integer nanoseconds everywhere (EuRoC's native unit): exact, and safe to compare for
// equality. TUM files store seconds with up to nine decimals, which parse into nanoseconds without loss.
using TimestampNs = std::int64_t;

inline double NsToSeconds(TimestampNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }

struct StampedPose {
  TimestampNs t_ns = 0;
  SE3d T_w_x;  // pose of the tracked frame x (body or camera, see Trajectory::frame) in the world
};

struct Trajectory {
  // Strictly increasing t_ns when read strictly (io::StampOrder::kStrict, the readers' default) or built by the
  // pipeline; a reader asked for io::StampOrder::kAsWritten (only `attslam eval`) returns the rows in file order,
  // stamps possibly repeated or decreasing, and code that needs the invariant must not be given such a trajectory.
  std::vector<StampedPose> poses;
  std::string frame = "unknown";  // "body", "camera", ...: which frame the poses are of
  std::string source;             // the file it was read from, for messages

  bool empty() const { return poses.empty(); }
  std::size_t size() const { return poses.size(); }
};

}  // namespace attslam
