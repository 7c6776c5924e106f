#include "runtime/pipeline/stage_thread.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <system_error>
#include <utility>

namespace attslam::pipeline {
namespace {

std::string ErrnoText(int err) {
  return std::error_code(err, std::generic_category()).message();
}

// Names and pins the thread behind `handle`. Both calls act on another thread, which Linux allows; the thread is
// parked until this returns (see Start), so its body runs placed. A failed name does not skip the pin.
Status Place(pthread_t handle, const std::string& name, std::optional<int> core) {
  std::string problems;
  const std::string os_name = name.substr(0, StageThread::kMaxOsNameBytes);
  if (const int err = pthread_setname_np(handle, os_name.c_str()); err != 0) {
    problems = "naming the thread '" + os_name + "' failed (" + ErrnoText(err) + ")";
  }
  if (core.has_value()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(*core, &set);
    if (const int err = pthread_setaffinity_np(handle, sizeof(set), &set); err != 0) {
      problems += (problems.empty() ? "" : "; ") + std::string("pinning to core ") + std::to_string(*core) +
                  " failed (" + ErrnoText(err) + "), the thread runs unpinned";
    }
  }
  if (problems.empty()) return Status::Ok();
  return Status::Unsupported("StageThread '" + name + "': " + problems);
}

}  // namespace

static_assert(sizeof(cpu_set_t) <= 128, "ScopedThreadPin::previous_ holds a cpu_set_t");

Result<ScopedThreadPin> ScopedThreadPin::Pin(int core) {
  const int limit = static_cast<int>(std::thread::hardware_concurrency());
  if (core < 0 || (limit > 0 && core >= limit)) {
    return Status::InvalidArgument("pinning the calling thread: core " + std::to_string(core) +
                                   " is out of range; expected 0 <= core < " + std::to_string(limit));
  }
  ScopedThreadPin pin(core);
  cpu_set_t previous;
  CPU_ZERO(&previous);
  if (const int err = pthread_getaffinity_np(pthread_self(), sizeof(previous), &previous); err != 0) {
    pin.status_ = Status::Unsupported("reading the calling thread's CPU set failed (" + ErrnoText(err) +
                                      "), the thread runs unpinned");
    return pin;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  if (const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set); err != 0) {
    pin.status_ = Status::Unsupported("pinning the calling thread to core " + std::to_string(core) + " failed (" +
                                      ErrnoText(err) + "), the thread runs unpinned");
    return pin;
  }
  std::memcpy(pin.previous_.data(), &previous, sizeof(previous));
  pin.restore_ = true;
  return pin;
}

ScopedThreadPin::ScopedThreadPin(ScopedThreadPin&& other) noexcept
    : core_(other.core_), status_(std::move(other.status_)), restore_(other.restore_), previous_(other.previous_) {
  other.restore_ = false;
}

ScopedThreadPin::~ScopedThreadPin() {
  if (!restore_) return;
  cpu_set_t previous;
  std::memcpy(&previous, previous_.data(), sizeof(previous));
  pthread_setaffinity_np(pthread_self(), sizeof(previous), &previous);  // best effort: nothing to report to
}

double CurrentThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Result<StageThread> StageThread::Start(std::string name, std::optional<int> core,
                                       std::function<void(std::stop_token)> body) {
  if (name.empty()) {
    return Status::InvalidArgument("StageThread: the name is empty; expected a stage name such as \"tracking\"");
  }
  if (!body) return Status::InvalidArgument("StageThread '" + name + "': the body is empty; expected a callable");
  if (core.has_value()) {
    // 0 means "unknown"; then only cpu_set_t's own bound applies and the OS judges the rest.
    const unsigned hardware = std::thread::hardware_concurrency();
    const long limit = hardware != 0 ? static_cast<long>(hardware) : static_cast<long>(CPU_SETSIZE);
    if (*core < 0 || *core >= limit) {
      return Status::InvalidArgument("StageThread '" + name + "': core " + std::to_string(*core) +
                                     " is out of range; expected 0 <= core < " + std::to_string(limit) +
                                     (hardware != 0 ? " (the hardware concurrency)" : " (CPU_SETSIZE)"));
    }
  }

  StageThread stage(std::move(name), core);
  // The body waits for `placed` so that it starts named and on its core. An atomic wait, not a latch: the
  // thread owns its share of the flag, so moving the StageThread while the thread starts is harmless.
  auto placed = std::make_shared<std::atomic<bool>>(false);
  stage.thread_ = std::jthread([placed, body = std::move(body)](std::stop_token stop) {
    placed->wait(false, std::memory_order_acquire);
    body(std::move(stop));
  });
  stage.placement_ = Place(stage.thread_.native_handle(), stage.name_, core);
  placed->store(true, std::memory_order_release);
  placed->notify_one();
  return stage;
}

}  // namespace attslam::pipeline
