// Two-view initialisation on a thread of its own, beside tracking (issue 17: a flat tail).
//
// Before a map exists, every frame that moves since the reference costs the initialiser its level-0 matching
// (about 3 ms with the initialisation's 5x features) and a two-view solve (4 to 20 ms), which on the tracking
// thread made 2 to 3 % of a run's frames 5 to 10 times slower than the median. With the worker, the tracking
// thread only hands the frame over (a copy into buffers reused from frame to frame) and goes on; the worker,
// on the second core where mapping is idle until the first map, runs TwoViewInitializer::Add on the newest frame
// handed over. Frames that arrive while it is busy are not attempted (a camera at 20 Hz and a 10 ms attempt
// lose none; an offline replay as fast as tracking goes loses some, as ORB-SLAM's live mode does).
//
// The hand-over is one slot and one atomic state, no lock:
//   idle --Submit (tracking)--> submitted --the attempt (worker)--> done --Take (tracking)--> idle
// Submit and Take are tracking's, only in the states named; the worker touches the slot, the initialiser and the
// keyframe ids only between submitted and done, so each has one owner at a time and release/acquire on the state
// orders the hand-over. The wait is std::atomic::wait (a futex), not a lock.
//
// The synchronous pipeline has no worker: Tracker then calls the initialiser inline, as before, and the
// deterministic single-thread results are unchanged.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>

#include "kernels/common/status.h"
#include "runtime/core/trace.h"
#include "runtime/map/messages.h"
#include "runtime/pipeline/stage_thread.h"
#include "runtime/tracking/tracked_frame.h"
#include "runtime/tracking/two_view_initializer.h"

namespace attslam::tracking {

// What one attempt on one frame gave.
struct InitOutcome {
  std::int64_t frame_index = -1;
  InitAttempt attempt;             // attempt.step is what Add returned
  InitSolve solve;                 // attempt.step == kMapMade
  map::InitialMapMessage message;  // attempt.step == kMapMade: the new map, for tracking to send to mapping
};

class InitWorker {
 public:
  // initializer and ids: the tracker's, which it does not touch while an attempt is submitted. Both outlive this.
  InitWorker(TwoViewInitializer* initializer, KeyFrameIds* ids);
  ~InitWorker();  // Stop()
  InitWorker(const InitWorker&) = delete;
  InitWorker& operator=(const InitWorker&) = delete;

  // Starts the thread ("attslam-init", pinned to `core` if given); each attempt is a slice on `track` if not null
  // (the worker is then the track's only writer).
  Status Start(std::optional<int> core, trace::Track* track);
  // Waits for the attempt in progress, if any, and joins. Idempotent.
  void Stop();

  // Tracking thread.
  bool idle() const { return state_.load(std::memory_order_acquire) == kIdle; }
  // Hands `frame` (of map `map_id`) to the worker. Only when idle().
  void Submit(const TrackedFrame& frame, int map_id);
  // The finished attempt, once there is one (then idle() again): valid until the next Submit. Null otherwise.
  InitOutcome* Take();
  // End of stream: waits for the attempt in progress, if any, then Take().
  InitOutcome* AwaitTake();

 private:
  enum State : int { kIdle, kSubmitted, kDone, kStopped };
  void Run();

  TwoViewInitializer* initializer_;
  KeyFrameIds* ids_;
  TrackedFrame job_;  // the frame handed over; its buffers are reused
  int map_id_ = 0;
  InitOutcome outcome_;
  std::atomic<int> state_{kIdle};
  trace::Track* trace_ = nullptr;
  std::optional<pipeline::StageThread> thread_;
};

}  // namespace attslam::tracking
