// `attslam run --loop N` (RunOptions::loops): the sequence played N times as one flight. Stamps continue across
// loops, the ground truth is looped with them (so the ATE is still computed), and stats.json reports each loop.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/io/tum.h"
#include "runtime/slam/run.h"
#include "runtime/synth/synthesize.h"

namespace attslam::slam {
namespace {

namespace fs = std::filesystem;

TEST(RunLoop, ThreeLoopsAreOneFlightWithContinuingStampsAndAReportPerLoop) {
  const fs::path root = fs::temp_directory_path() / ("attslam_run_loop_" + std::to_string(::getpid()));
  fs::remove_all(root);
  synth::SynthOptions so;
  so.out = root / "seq";
  so.start_s = 20;  // moving: it initialises within the loop
  so.duration_s = 5;
  ASSERT_TRUE(synth::Synthesize(so).ok());

  RunOptions o;
  o.sequence = root / "seq";
  o.out = root / "out";
  o.threads = 1;
  o.loops = 3;
  const Result<RunSummary> r = RunSequence(o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  constexpr int kFrames = 101;  // 5 s at 20 Hz, both ends included
  EXPECT_EQ(r->frames, 3 * kFrames);

  std::ifstream in(o.out / "stats.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  ASSERT_EQ(stats["loops"].size(), 3u);
  std::size_t maps = 0;
  for (int k = 0; k < 3; ++k) {
    const nlohmann::json& loop = stats["loops"][k];
    EXPECT_EQ(loop["loop"].get<int>(), k);
    EXPECT_EQ(loop["frames"].get<int>(), kFrames);
    EXPECT_TRUE(loop["complete"].get<bool>());
    EXPECT_GT(loop["rss_mb"].get<double>(), 1.0);
    EXPECT_GE(loop["peak_rss_mb"].get<double>(), loop["rss_mb"].get<double>());
    EXPECT_GE(loop["maps_so_far"].get<std::size_t>(), maps);
    maps = loop["maps_so_far"].get<std::size_t>();
  }
  EXPECT_GT(stats["loops"][0]["tracked_frames"].get<int>(), 0);
  EXPECT_GT(stats["loops"][0]["map_points"].get<int>(), 0);

  // Stamps: the trajectory's increase strictly across the loop boundaries, loop k shifted by k * (span + 50 ms).
  const Result<Trajectory> t = io::ReadTumTrajectory(o.out / "trajectory.txt");
  ASSERT_TRUE(t.ok()) << t.status().message();
  const TimestampNs first = t->poses.front().t_ns, last = t->poses.back().t_ns;
  const TimestampNs period = 5'000'000'000 + 50'000'000;
  EXPECT_GT(last - first, period) << "tracked frames come from more than one loop";
  // The looped ground truth pairs with the later loops too.
  ASSERT_TRUE(stats.contains("ate")) << stats.dump(2);
  EXPECT_LT(stats["ate"]["rmse_m"].get<double>(), 0.05) << stats["ate"].dump();
  fs::remove_all(root);
}

TEST(RunLoop, LessThanOneLoopIsRefused) {
  RunOptions o;
  o.sequence = fs::temp_directory_path();
  o.loops = 0;
  const Result<RunSummary> r = RunSequence(o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "loops: expected at least 1, got 0");
}

}  // namespace
}  // namespace attslam::slam
