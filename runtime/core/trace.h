// Per-stage trace of a run in Chrome's trace-event format (loads in ui.perfetto.dev and chrome://tracing).
//
// One Track per thread (tracking, mapping, saliency). A track is written by exactly one thread at a time (in the
// synchronous mode mapping runs on the tracking thread and records on the tracking track), so recording needs no
// lock and no atomic: each event is a plain store into a ring allocated when the track is made. When the ring is
// full the oldest events are overwritten (the end of a run is what a user looks at after a stall) and counted.
// Event names and argument names are string literals: an event is a few pointers and numbers, never a string.
// The Recorder writes the JSON once every writer has stopped (the end of `attslam run`, Ctrl-C included: the run
// loop stops at the next frame and writes its outputs).
//
//   trace::Track* t = recorder.AddTrack("tracking");       // before the threads start
//   const SteadyClock::time_point t0 = SteadyClock::now();
//   ...                                                      // the stage
//   trace::EndStage(t, "orb", frame, t0, &timings.orb_ms);  // adds the ms and, when t is not null, a slice
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "runtime/core/stopwatch.h"

namespace attslam::trace {

inline constexpr int kMaxArgs = 6;

struct Arg {
  const char* name = nullptr;  // a literal; null: unused
  double value = 0;
};

struct Event {
  enum class Kind : std::uint8_t { kSlice, kCounter };
  const char* name = nullptr;  // a literal
  Kind kind = Kind::kSlice;
  SteadyClock::time_point begin;
  SteadyClock::duration duration{};  // slices
  std::int64_t frame = -1;           // the frame the work was for; -1: none
  std::array<Arg, kMaxArgs> args{};  // counters: args[0] is the value
};

class Track {
 public:
  Track(std::string name, int tid, std::size_t capacity);

  // A complete slice [begin, end) of stage `name` for `frame`, with up to kMaxArgs numbers.
  void Slice(const char* name, SteadyClock::time_point begin, SteadyClock::time_point end, std::int64_t frame,
             std::initializer_list<Arg> args = {});
  // A counter sample (a line in the viewer): `name` takes `value` at `at`.
  void Counter(const char* name, double value, SteadyClock::time_point at);

  const std::string& name() const { return name_; }
  int tid() const { return tid_; }
  std::uint64_t recorded() const { return written_; }
  // Events lost to the ring's wrap-around (the oldest).
  std::uint64_t overwritten() const { return written_ > ring_.size() ? written_ - ring_.size() : 0; }
  // The kept events, oldest first.
  template <typename F>
  void ForEach(F&& f) const {
    const std::uint64_t n = written_ - overwritten();
    for (std::uint64_t i = written_ - n; i < written_; ++i) f(ring_[i % ring_.size()]);
  }

 private:
  Event& Next() { return ring_[written_++ % ring_.size()]; }

  std::string name_;
  int tid_;
  std::vector<Event> ring_;
  std::uint64_t written_ = 0;
};

class Recorder {
 public:
  // Every track holds `capacity_per_track` events (136 bytes each), allocated in AddTrack.
  explicit Recorder(std::size_t capacity_per_track = kDefaultCapacity);

  // 2^16 events per track: at about 15 slices per tracked frame, over 4000 frames of tracking (EuRoC's longest
  // sequences hold 3700) before the ring wraps; about 9 MB per track.
  static constexpr std::size_t kDefaultCapacity = std::size_t{1} << 16;

  // Makes a track for one thread. Not thread-safe: call before the threads start. The pointer stays valid for the
  // recorder's lifetime.
  Track* AddTrack(std::string thread_name);

  // Chrome trace-event JSON: a thread-name record per track, then its slices ("X", microseconds since the
  // recorder was made, args.frame) and counters ("C"); otherData holds the events recorded and overwritten per
  // track. Call only once no thread records any more (the run writes it with io::WriteFileAtomic).
  std::string Json() const;

  SteadyClock::time_point epoch() const { return epoch_; }
  const std::vector<std::unique_ptr<Track>>& tracks() const { return tracks_; }

 private:
  SteadyClock::time_point epoch_;
  std::size_t capacity_;
  std::vector<std::unique_ptr<Track>> tracks_;
};

// Ends a stage begun at `begin`: adds its milliseconds to *accumulate_ms (when not null) and, when tracing, records
// the slice. The one clock read serves both, so the trace and frames.csv tell the same times.
inline void EndStage(Track* track, const char* name, std::int64_t frame, SteadyClock::time_point begin,
                     double* accumulate_ms, std::initializer_list<Arg> args = {}) {
  const SteadyClock::time_point end = SteadyClock::now();
  if (accumulate_ms != nullptr) *accumulate_ms += std::chrono::duration<double, std::milli>(end - begin).count();
  if (track != nullptr) track->Slice(name, begin, end, frame, args);
}

}  // namespace attslam::trace
