#include "runtime/slam/replay_pacer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <thread>

#include "kernels/common/format.h"

namespace attslam::slam {

Status RealtimeOptions::Validate() const {
  if (!(rate > 0.0 && std::isfinite(rate))) {
    return Status::InvalidArgument("RealtimeOptions.rate: must be > 0 and finite, got " + MessageNumber(rate));
  }
  if (queue_depth < 1) {
    return Status::InvalidArgument("RealtimeOptions.queue_depth: must be >= 1, got " + std::to_string(queue_depth));
  }
  return Status::Ok();
}

std::string RealtimeOptions::PolicyName() const {
  return queue_depth == 1 ? "drop" : "queue:" + std::to_string(queue_depth);
}

Result<int> ParseRealtimePolicy(std::string_view text) {
  if (text == "drop") return 1;
  constexpr std::string_view kQueue = "queue:";
  if (text.substr(0, kQueue.size()) == kQueue) {
    const std::string_view digits = text.substr(kQueue.size());
    int depth = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), depth);
    if (ec == std::errc() && end == digits.data() + digits.size() && !digits.empty() && depth >= 1) return depth;
  }
  return Status::InvalidArgument("expected drop or queue:N with N >= 1, got '" + std::string(text) + "'");
}

ReplayPacer::ReplayPacer(const RealtimeOptions& options, TimestampNs first_stamp, SteadyClock::time_point start)
    : options_(options), first_stamp_(first_stamp), start_(start) {}

SteadyClock::time_point ReplayPacer::Arrival(TimestampNs stamp) const {
  const double after_ns = static_cast<double>(stamp - first_stamp_) / options_.rate;
  return start_ + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double, std::nano>(after_ns));
}

bool ReplayPacer::Dropped(std::optional<TimestampNs> later_stamp, SteadyClock::time_point now) const {
  return later_stamp && Arrival(*later_stamp) <= now;
}

double ReplayPacer::WaitForArrival(TimestampNs stamp, const std::atomic<bool>* stop) const {
  const SteadyClock::time_point arrival = Arrival(stamp);
  constexpr auto kSlice = std::chrono::milliseconds(20);  // how soon a Ctrl-C is noticed while waiting
  for (SteadyClock::time_point now = SteadyClock::now(); now < arrival; now = SteadyClock::now()) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) return 0.0;
    std::this_thread::sleep_until(std::min(arrival, now + kSlice));
  }
  return std::max(0.0, std::chrono::duration<double, std::milli>(SteadyClock::now() - arrival).count());
}

}  // namespace attslam::slam
