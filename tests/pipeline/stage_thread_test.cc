#include "runtime/pipeline/stage_thread.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <string>
#include <thread>

namespace attslam::pipeline {
namespace {

std::string CurrentThreadName() {
  char buf[32] = {};
  if (pthread_getname_np(pthread_self(), buf, sizeof(buf)) != 0) return "<error>";
  return buf;
}

TEST(StageThread, RunsNamedAndStopsViaStopToken) {
  std::atomic<int> iterations{0};
  std::atomic<bool> saw_stop{false};
  std::string os_name;  // written by the stage, read after Join
  Result<StageThread> stage = StageThread::Start("attslam-track", std::nullopt, [&](std::stop_token stop) {
    os_name = CurrentThreadName();
    while (!stop.stop_requested()) {
      iterations.fetch_add(1, std::memory_order_relaxed);
      std::this_thread::yield();
    }
    saw_stop.store(true);
  });
  ASSERT_TRUE(stage.ok()) << stage.status().ToString();
  EXPECT_TRUE(stage->placement_status().ok()) << stage->placement_status().ToString();
  EXPECT_EQ(stage->name(), "attslam-track");
  EXPECT_FALSE(stage->core().has_value());
  while (iterations.load(std::memory_order_relaxed) == 0) std::this_thread::yield();
  EXPECT_TRUE(stage->joinable());
  EXPECT_FALSE(saw_stop.load());  // only a stop request ends the loop
  stage->RequestStop();
  stage->Join();
  EXPECT_FALSE(stage->joinable());
  EXPECT_TRUE(saw_stop.load());
  EXPECT_EQ(os_name, "attslam-track");
  stage->Join();  // a second Join is a no-op
}

TEST(StageThread, DestructionRequestsStopAndJoins) {
  std::atomic<bool> started{false}, saw_stop{false};
  {
    Result<StageThread> stage = StageThread::Start("attslam-map", std::nullopt, [&](std::stop_token stop) {
      started.store(true);
      while (!stop.stop_requested()) std::this_thread::yield();
      saw_stop.store(true);
    });
    ASSERT_TRUE(stage.ok()) << stage.status().ToString();
    StageThread moved = std::move(stage).value();  // the running thread survives a move
    while (!started.load()) std::this_thread::yield();
    EXPECT_TRUE(moved.joinable());
  }
  EXPECT_TRUE(saw_stop.load());
}

TEST(StageThread, LongNameIsCutForTheOsOnly) {
  const std::string name = "attslam-mapping-stage";  // 21 bytes, Linux keeps 15
  std::string os_name;
  Result<StageThread> stage =
      StageThread::Start(name, std::nullopt, [&](std::stop_token) { os_name = CurrentThreadName(); });
  ASSERT_TRUE(stage.ok()) << stage.status().ToString();
  EXPECT_TRUE(stage->placement_status().ok()) << stage->placement_status().ToString();
  stage->Join();
  EXPECT_EQ(os_name, "attslam-mapping");
  EXPECT_EQ(stage->name(), name);
}

// The tracking thread's pin: the calling thread runs on the core while the pin lives, with its old CPU set after.
TEST(ScopedThreadPin, PinsTheCallingThreadAndGivesItsCpuSetBack) {
  std::thread([] {
    cpu_set_t before;
    CPU_ZERO(&before);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(before), &before), 0);
    int core = -1;
    for (int c = 0; c < CPU_SETSIZE && core < 0; ++c) {
      if (CPU_ISSET(c, &before)) core = c;
    }
    ASSERT_GE(core, 0);
    {
      Result<ScopedThreadPin> pin = ScopedThreadPin::Pin(core);
      ASSERT_TRUE(pin.ok()) << pin.status().ToString();
      ASSERT_TRUE(pin->status().ok()) << pin->status().ToString();
      cpu_set_t now;
      CPU_ZERO(&now);
      ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(now), &now), 0);
      EXPECT_EQ(CPU_COUNT(&now), 1);
      EXPECT_TRUE(CPU_ISSET(core, &now));
      EXPECT_EQ(sched_getcpu(), core);
    }
    cpu_set_t after;
    CPU_ZERO(&after);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(after), &after), 0);
    EXPECT_TRUE(CPU_EQUAL(&before, &after));
  }).join();
  const Result<ScopedThreadPin> bad = ScopedThreadPin::Pin(static_cast<int>(std::thread::hardware_concurrency()));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("out of range"), std::string::npos) << bad.status().ToString();
}

TEST(StageThread, PinsToTheRequestedCore) {
  // A core this process may run on (a cpuset or taskset can exclude some).
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(sched_getaffinity(0, sizeof(allowed), &allowed), 0);
  int core = -1;
  for (int c = static_cast<int>(std::thread::hardware_concurrency()) - 1; c >= 0 && core < 0; --c) {
    if (CPU_ISSET(c, &allowed)) core = c;
  }
  ASSERT_GE(core, 0);

  int cpus_in_mask = -1, core_in_mask = -1, running_on = -1;
  Result<StageThread> stage = StageThread::Start("attslam-pinned", core, [&](std::stop_token) {
    cpu_set_t mine;
    CPU_ZERO(&mine);
    if (pthread_getaffinity_np(pthread_self(), sizeof(mine), &mine) == 0) {
      cpus_in_mask = CPU_COUNT(&mine);
      core_in_mask = CPU_ISSET(core, &mine) ? 1 : 0;
    }
    running_on = sched_getcpu();
  });
  ASSERT_TRUE(stage.ok()) << stage.status().ToString();
  ASSERT_TRUE(stage->placement_status().ok()) << stage->placement_status().ToString();
  EXPECT_EQ(stage->core(), core);
  stage->Join();
  EXPECT_EQ(cpus_in_mask, 1);  // pinned before the body ran
  EXPECT_EQ(core_in_mask, 1);
  EXPECT_EQ(running_on, core);
}

TEST(StageThread, BadArgumentsAreInvalidArgumentAndStartNothing) {
  const int hardware = static_cast<int>(std::thread::hardware_concurrency());
  ASSERT_GT(hardware, 0);
  std::atomic<int> runs{0};
  auto body = [&](std::stop_token) { runs.fetch_add(1); };

  Result<StageThread> too_high = StageThread::Start("attslam-x", hardware, body);
  ASSERT_FALSE(too_high.ok());
  EXPECT_EQ(too_high.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(too_high.status().message().find("core " + std::to_string(hardware)), std::string::npos)
      << too_high.status().message();
  EXPECT_NE(too_high.status().message().find("expected 0 <= core < " + std::to_string(hardware)), std::string::npos)
      << too_high.status().message();

  Result<StageThread> negative = StageThread::Start("attslam-x", -1, body);
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.status().code(), StatusCode::kInvalidArgument);

  Result<StageThread> unnamed = StageThread::Start("", std::nullopt, body);
  ASSERT_FALSE(unnamed.ok());
  EXPECT_EQ(unnamed.status().code(), StatusCode::kInvalidArgument);

  Result<StageThread> no_body = StageThread::Start("attslam-x", std::nullopt, nullptr);
  ASSERT_FALSE(no_body.ok());
  EXPECT_EQ(no_body.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_body.status().message().find("'attslam-x'"), std::string::npos);

  EXPECT_EQ(runs.load(), 0);
}

}  // namespace
}  // namespace attslam::pipeline
