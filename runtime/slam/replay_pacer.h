// Realtime replay of a recorded sequence (attslam run --realtime): each frame is delivered when a camera would
// have delivered it, at start + (stamp - first stamp) / rate on the steady clock, instead of as fast as tracking
// goes. Unpaced, a run goes through EuRoC at about 6x the camera rate, so mapping on the second core is busy
// whenever tracking wants a keyframe; paced, the run sees the timing a robot flying at 20 Hz sees.
//
// A frame that arrives while tracking is still busy with an earlier one waits in a queue of bounded depth; when
// more frames have arrived than the queue holds, the oldest waiting ones are dropped. Depth 1 ("drop") keeps only
// the newest frame, which is what a live camera driver hands ORB-SLAM; "queue:N" keeps the N newest.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "kernels/common/status.h"
#include "runtime/core/stopwatch.h"
#include "runtime/core/trajectory.h"

namespace attslam::slam {

struct RealtimeOptions {
  bool enabled = false;
  double rate = 1.0;    // replay speed: 2 delivers the frames twice as fast as they were recorded
  int queue_depth = 1;  // frames that may wait for tracking (>= 1): 1 is "drop", N is "queue:N"

  Status Validate() const;
  std::string PolicyName() const;  // "drop" or "queue:N"
};

// "drop" -> 1, "queue:N" -> N (N >= 1); anything else is an error that quotes the text.
Result<int> ParseRealtimePolicy(std::string_view text);

class ReplayPacer {
 public:
  // first_stamp: the stamp delivered at `start`.
  ReplayPacer(const RealtimeOptions& options, TimestampNs first_stamp, SteadyClock::time_point start);

  // When the frame stamped `stamp` arrives.
  SteadyClock::time_point Arrival(TimestampNs stamp) const;

  // Whether a frame is dropped when tracking becomes free at `now`: it is, when the frame queue_depth places
  // after it (stamped `later_stamp`; none at the end of the sequence) has already arrived, since the queue then
  // holds queue_depth newer frames.
  bool Dropped(std::optional<TimestampNs> later_stamp, SteadyClock::time_point now) const;

  // Sleeps until the frame stamped `stamp` has arrived (in slices of at most 20 ms, returning early when *stop
  // is set). Returns how long it had already waited when tracking took it, in ms (0 if tracking waited for it).
  double WaitForArrival(TimestampNs stamp, const std::atomic<bool>* stop) const;

  int queue_depth() const { return options_.queue_depth; }

 private:
  RealtimeOptions options_;
  TimestampNs first_stamp_;
  SteadyClock::time_point start_;
};

}  // namespace attslam::slam
