#include "runtime/tracking/init_worker.h"

#include <utility>

#include "runtime/core/stopwatch.h"

namespace attslam::tracking {

InitWorker::InitWorker(TwoViewInitializer* initializer, KeyFrameIds* ids) : initializer_(initializer), ids_(ids) {
  ATTSLAM_CHECK(initializer_ != nullptr && ids_ != nullptr);
}

InitWorker::~InitWorker() {
  Stop();
}

Status InitWorker::Start(std::optional<int> core, trace::Track* track) {
  ATTSLAM_CHECK(!thread_.has_value());
  trace_ = track;
  Result<pipeline::StageThread> thread =
      pipeline::StageThread::Start("attslam-init", core, [this](std::stop_token) { Run(); });
  if (!thread.ok()) return thread.status();
  thread_.emplace(std::move(*thread));
  return Status::Ok();
}

void InitWorker::Stop() {
  if (!thread_) return;
  // An attempt in progress finishes (its compare-exchange to done then fails and the worker sees the stop).
  state_.exchange(kStopped, std::memory_order_acq_rel);
  state_.notify_one();
  thread_->Join();
  thread_.reset();
}

void InitWorker::Submit(const TrackedFrame& frame, int map_id) {
  ATTSLAM_CHECK(state_.load(std::memory_order_relaxed) == kIdle);
  job_.index = frame.index;
  job_.stamp = frame.stamp;
  job_.features = frame.features;  // vector copies into the capacity of earlier frames: no allocation once warm
  job_.weights = frame.weights;
  map_id_ = map_id;
  state_.store(kSubmitted, std::memory_order_release);
  state_.notify_one();
}

InitOutcome* InitWorker::Take() {
  if (state_.load(std::memory_order_acquire) != kDone) return nullptr;
  state_.store(kIdle, std::memory_order_relaxed);  // the worker writes again only after the next Submit
  return &outcome_;
}

InitOutcome* InitWorker::AwaitTake() {
  for (int s = state_.load(std::memory_order_acquire); s == kSubmitted; s = state_.load(std::memory_order_acquire)) {
    state_.wait(s, std::memory_order_acquire);
  }
  return Take();
}

void InitWorker::Run() {
  for (;;) {
    int s = state_.load(std::memory_order_acquire);
    while (s != kSubmitted && s != kStopped) {
      state_.wait(s, std::memory_order_acquire);
      s = state_.load(std::memory_order_acquire);
    }
    if (s == kStopped) return;
    const SteadyClock::time_point t0 = SteadyClock::now();
    InitTimings timings;
    const InitStep step = initializer_->Add(job_, map_id_, ids_, &outcome_.message, &timings);
    outcome_.frame_index = job_.index;
    outcome_.attempt = initializer_->last_attempt();
    outcome_.attempt.step = step;
    if (step == InitStep::kMapMade) outcome_.solve = initializer_->last_solve();
    if (trace_ != nullptr) {
      trace_->Slice("initialise.attempt", t0, SteadyClock::now(), job_.index,
                    {{"matching_ms", timings.matching_ms},
                     {"two_view_ms", timings.solve_ms},
                     {"map_made", step == InitStep::kMapMade ? 1.0 : 0.0}});
    }
    int expected = kSubmitted;
    if (!state_.compare_exchange_strong(expected, kDone, std::memory_order_acq_rel)) return;  // stopped meanwhile
    state_.notify_all();                                                                      // AwaitTake
  }
}

}  // namespace attslam::tracking
