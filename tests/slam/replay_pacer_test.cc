// The realtime replay's clock (slam/replay_pacer.h): when a frame arrives, when it is dropped, and its policy names.
#include "runtime/slam/replay_pacer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>

namespace attslam::slam {
namespace {

using std::chrono::milliseconds;

constexpr TimestampNs kFirst = 1'403'715'273'262'140'000;  // a EuRoC stamp
constexpr TimestampNs kPeriod = 50'000'000;                // 20 Hz

TEST(ReplayPacer, FramesArriveAtTheirStampsOverTheRate) {
  const SteadyClock::time_point start{};
  RealtimeOptions o;
  o.rate = 2.0;
  const ReplayPacer pacer(o, kFirst, start);
  EXPECT_EQ(pacer.Arrival(kFirst), start);
  EXPECT_EQ(pacer.Arrival(kFirst + kPeriod), start + milliseconds(25));
  EXPECT_EQ(pacer.Arrival(kFirst + 40 * kPeriod), start + milliseconds(1000));
}

// Depth 1 (drop): frame i is dropped as soon as frame i + 1 has arrived; depth 3 waits for frame i + 3.
TEST(ReplayPacer, AFrameIsDroppedOnceTheQueueHoldsDepthNewerFrames) {
  const SteadyClock::time_point start{};
  RealtimeOptions o;
  const ReplayPacer drop(o, kFirst, start);
  EXPECT_FALSE(drop.Dropped(kFirst + kPeriod, start + milliseconds(49)));
  EXPECT_TRUE(drop.Dropped(kFirst + kPeriod, start + milliseconds(50)));
  EXPECT_FALSE(drop.Dropped(std::nullopt, start + milliseconds(10'000))) << "the last frame is never dropped";
  o.queue_depth = 3;
  const ReplayPacer queue(o, kFirst, start);
  EXPECT_EQ(queue.queue_depth(), 3);
  EXPECT_FALSE(queue.Dropped(kFirst + 3 * kPeriod, start + milliseconds(149)));
  EXPECT_TRUE(queue.Dropped(kFirst + 3 * kPeriod, start + milliseconds(150)));
}

TEST(ReplayPacer, WaitReturnsHowLongALateFrameHadWaitedAndStopsOnRequest) {
  const SteadyClock::time_point start = SteadyClock::now() - milliseconds(200);
  const ReplayPacer pacer(RealtimeOptions{}, kFirst, start);
  // Frame 2 arrived 100 ms after start, so at least 100 ms ago: no sleep, its wait is at least that.
  EXPECT_GE(pacer.WaitForArrival(kFirst + 2 * kPeriod, nullptr), 100.0);
  // An arrival an hour away with the stop flag set: returns at once.
  const std::atomic<bool> stop{true};
  const SteadyClock::time_point t0 = SteadyClock::now();
  EXPECT_EQ(pacer.WaitForArrival(kFirst + 72'000 * kPeriod, &stop), 0.0);
  EXPECT_LT(SteadyClock::now() - t0, std::chrono::minutes(1));
}

TEST(ReplayPacer, PoliciesParseAndBadOnesAreNamed) {
  EXPECT_EQ(*ParseRealtimePolicy("drop"), 1);
  EXPECT_EQ(*ParseRealtimePolicy("queue:1"), 1);
  EXPECT_EQ(*ParseRealtimePolicy("queue:8"), 8);
  for (const char* bad : {"queue:0", "queue:", "queue:-2", "queue:3x", "Drop", "", "queue 4"}) {
    const Result<int> r = ParseRealtimePolicy(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().message(), "expected drop or queue:N with N >= 1, got '" + std::string(bad) + "'");
  }
  RealtimeOptions o;
  EXPECT_EQ(o.PolicyName(), "drop");
  o.queue_depth = 4;
  EXPECT_EQ(o.PolicyName(), "queue:4");
  EXPECT_TRUE(o.Validate().ok());
  o.rate = 0;
  EXPECT_EQ(o.Validate().message(), "RealtimeOptions.rate: must be > 0 and finite, got 0");
  o.rate = 1;
  o.queue_depth = 0;
  EXPECT_EQ(o.Validate().message(), "RealtimeOptions.queue_depth: must be >= 1, got 0");
}

}  // namespace
}  // namespace attslam::slam
