// StageThread: one pipeline stage on its own named (and optionally pinned) thread.
//
// A std::jthread whose body receives the std::stop_token of the thread. Start names the OS thread (what top -H,
// perf and gdb show) and pins it before the body runs, so the body never executes on the wrong core. Destruction
// (or move-assignment over a running stage) requests stop and joins.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>

#include "kernels/common/status.h"

namespace attslam::pipeline {

// CPU time the calling thread has used so far (CLOCK_THREAD_CPUTIME_ID), in seconds: what a stage reports as its
// load when it ends.
double CurrentThreadCpuSeconds();

// Pins the calling thread (the tracking stage runs on the caller's thread) to `core` while it lives, and gives it
// back its previous CPU set on destruction. InvalidArgument for a core outside [0, hardware concurrency); a pin the
// OS refuses leaves the thread where it was and status() says why (not fatal, as for StageThread).
class ScopedThreadPin {
 public:
  static Result<ScopedThreadPin> Pin(int core);
  ScopedThreadPin(ScopedThreadPin&& other) noexcept;
  ScopedThreadPin& operator=(ScopedThreadPin&&) = delete;
  ScopedThreadPin(const ScopedThreadPin&) = delete;
  ~ScopedThreadPin();

  int core() const { return core_; }
  const Status& status() const { return status_; }

 private:
  explicit ScopedThreadPin(int core) : core_(core) {}

  int core_;
  Status status_;
  bool restore_ = false;
  std::array<unsigned char, 128> previous_{};  // the cpu_set_t before the pin (1024 CPUs)
};

class StageThread {
 public:
  // Linux limits thread names to 15 bytes; a longer name is cut for the OS and kept whole in name().
  static constexpr std::size_t kMaxOsNameBytes = 15;

  // Starts `body` on a new thread named `name`, pinned to `core` if given.
  // InvalidArgument (and no thread) for an empty name, an empty body, or a core outside [0, hardware
  // concurrency). A pin the OS refuses (e.g. the core is outside this process's cpuset) is not fatal: the stage
  // runs unpinned and placement_status() says why.
  static Result<StageThread> Start(std::string name, std::optional<int> core,
                                   std::function<void(std::stop_token)> body);

  StageThread(StageThread&&) noexcept = default;
  StageThread& operator=(StageThread&&) noexcept = default;
  ~StageThread() = default;  // std::jthread: request_stop(), then join()

  const std::string& name() const { return name_; }
  std::optional<int> core() const { return core_; }
  // Ok, or why the thread is not named / not pinned as requested (it runs regardless).
  const Status& placement_status() const { return placement_; }

  void RequestStop() { thread_.request_stop(); }
  // Waits for the body to return; a no-op once joined.
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  bool joinable() const { return thread_.joinable(); }

 private:
  StageThread(std::string name, std::optional<int> core) : name_(std::move(name)), core_(core) {}

  std::string name_;
  std::optional<int> core_;
  Status placement_;
  std::jthread thread_;  // last: destroyed (joined) first, before anything it might observe
};

}  // namespace attslam::pipeline
