// core/trace.h: slices and counters land in a fixed ring per thread, the oldest go first when it is full, and the
// JSON is Chrome's trace-event format (parsed back here) with microseconds since the recorder was made.
#include "runtime/core/trace.h"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>

#include <nlohmann/json.hpp>

namespace attslam::trace {
namespace {

using std::chrono::microseconds;

TEST(Trace, SlicesAndCountersBecomeChromeTraceEvents) {
  Recorder recorder(16);
  Track* tracking = recorder.AddTrack("tracking");
  Track* mapping = recorder.AddTrack("mapping \"2\"");
  const SteadyClock::time_point t0 = recorder.epoch();
  tracking->Slice("orb", t0 + microseconds(100), t0 + microseconds(350), 7, {{"keypoints", 1000}, {"fast_ms", 0.125}});
  tracking->Counter("inliers", 321, t0 + microseconds(400));
  mapping->Slice("local_ba", t0 + microseconds(1000), t0 + microseconds(6000), 7,
                 {{"alpha", std::numeric_limits<double>::quiet_NaN()}});
  mapping->Slice("message.reset", t0 + microseconds(7000), t0 + microseconds(7001), -1);

  const nlohmann::json j = nlohmann::json::parse(recorder.Json());
  const nlohmann::json& ev = j.at("traceEvents");
  ASSERT_EQ(ev.size(), 6u);  // two thread names, four events
  EXPECT_EQ(ev[0], nlohmann::json::parse(R"({"ph":"M","pid":1,"tid":1,"name":"thread_name",
                                            "args":{"name":"tracking"}})"));
  EXPECT_EQ(ev[1].at("name"), "orb");
  EXPECT_EQ(ev[1].at("ph"), "X");
  EXPECT_EQ(ev[1].at("tid"), 1);
  EXPECT_DOUBLE_EQ(ev[1].at("ts").get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(ev[1].at("dur").get<double>(), 250.0);
  EXPECT_EQ(ev[1].at("args"), nlohmann::json::parse(R"({"frame":7,"keypoints":1000,"fast_ms":0.125})"));
  EXPECT_EQ(ev[2].at("ph"), "C");
  EXPECT_DOUBLE_EQ(ev[2].at("ts").get<double>(), 400.0);
  EXPECT_EQ(ev[2].at("args"), nlohmann::json::parse(R"({"inliers":321})"));
  EXPECT_EQ(ev[3].at("args").at("name"), "mapping \"2\"");  // quotes escaped
  EXPECT_EQ(ev[3].at("tid"), 2);
  EXPECT_TRUE(ev[4].at("args").at("alpha").is_null());    // JSON has no NaN
  EXPECT_EQ(ev[5].at("args"), nlohmann::json::object());  // no frame, no args
  EXPECT_EQ(j.at("otherData").at("tracking"), nlohmann::json::parse(R"({"recorded":2,"overwritten":0})"));
}

TEST(Trace, AFullRingKeepsTheNewestEventsInOrderAndCountsTheRest) {
  Recorder recorder(4);
  Track* t = recorder.AddTrack("tracking");
  const SteadyClock::time_point t0 = recorder.epoch();
  for (int i = 0; i < 10; ++i) t->Slice("frame", t0 + microseconds(10 * i), t0 + microseconds(10 * i + 5), i);
  EXPECT_EQ(t->recorded(), 10u);
  EXPECT_EQ(t->overwritten(), 6u);
  std::vector<std::int64_t> kept;
  t->ForEach([&](const Event& e) { kept.push_back(e.frame); });
  EXPECT_EQ(kept, (std::vector<std::int64_t>{6, 7, 8, 9}));
  const nlohmann::json j = nlohmann::json::parse(recorder.Json());
  ASSERT_EQ(j.at("traceEvents").size(), 5u);
  EXPECT_EQ(j.at("traceEvents")[1].at("args").at("frame"), 6);
  EXPECT_EQ(j.at("otherData").at("tracking").at("overwritten"), 6);
}

TEST(Trace, EndStageAddsTheSameMillisecondsItRecords) {
  Recorder recorder(8);
  Track* t = recorder.AddTrack("tracking");
  double ms = 1.0;
  EndStage(t, "pose", 3, SteadyClock::now() - microseconds(2500), &ms);
  EXPECT_GE(ms, 3.5);
  double traced_ms = 0;
  t->ForEach([&](const Event& e) { traced_ms = std::chrono::duration<double, std::milli>(e.duration).count(); });
  EXPECT_DOUBLE_EQ(ms, 1.0 + traced_ms);
  double untraced = 0;
  EndStage(nullptr, "pose", 3, SteadyClock::now() - microseconds(1000), &untraced);  // off: only the time
  EXPECT_GE(untraced, 1.0);
  EXPECT_EQ(t->recorded(), 1u);
}

}  // namespace
}  // namespace attslam::trace
