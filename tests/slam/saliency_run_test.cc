// Attention-SLAM end to end. Synchronous mode: the saliency source runs on every frame before tracking and its map
// weights every keypoint, so maps precomputed from the same source (maps:DIR, the Salient-EuRoC layout) must give
// the very same run; the weights change the result against the baseline; a missing map stops the run naming the
// frame, with everything before it written. Two threads: the saliency stage (slam/saliency_stage.h) weights every
// keyframe from its own map, and a missing map stops the run too.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "runtime/io/sequence.h"
#include "runtime/saliency/saliency_source.h"
#include "runtime/slam/run.h"
#include "runtime/synth/synthesize.h"

namespace attslam::slam {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Field `column` of a CSV line (no quoting in frames.csv), and the column of `name` in its header (-1: none).
std::string Field(const std::string& line, int column) {
  std::stringstream ss(line);
  std::string field;
  for (int i = 0; i <= column; ++i) std::getline(ss, field, ',');
  return field;
}
int Column(const std::string& header, const std::string& name) {
  std::stringstream ss(header);
  std::string field;
  for (int i = 0; std::getline(ss, field, ','); ++i) {
    if (field == name) return i;
  }
  return -1;
}

class SaliencyRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs every test of this suite as its own process, two at a time.
    root_ = fs::path(::testing::TempDir()) / ("attslam_saliency_run_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    synth::SynthOptions o;
    o.out = root_ / "sequence";
    o.duration_s = 8.0;  // 161 frames of the built-in flight: initialises within the first second
    ASSERT_TRUE(synth::Synthesize(o).ok());
    // The centre-bias maps of every frame, as `attslam saliency --source centre` writes them.
    auto sequence = io::OpenSequence(root_ / "sequence");
    ASSERT_TRUE(sequence.ok());
    fs::create_directories(root_ / "maps");
    saliency::CenterBiasSaliency centre;
    cv::Mat map;
    for (std::size_t i = 0; i < sequence->frames.size(); ++i) {
      ASSERT_TRUE(centre.Predict(*sequence->LoadImage(i), map).ok());
      ASSERT_TRUE(cv::imwrite((root_ / "maps" / (std::to_string(sequence->frames[i].t_ns) + ".png")).string(), map));
    }
    stamps_ = sequence->stamps();
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  static Result<RunSummary> Run(const std::string& source, const fs::path& out, double floor = 16.0,
                                int threads = 1) {
    RunOptions o;
    o.sequence = root_ / "sequence";
    o.out = out;
    o.threads = threads;
    o.system.saliency = *saliency::SaliencySpec::Parse(source);
    o.system.tracking.weights.floor = floor;
    return RunSequence(o);
  }

  static fs::path root_;
  static std::vector<TimestampNs> stamps_;
};
fs::path SaliencyRun::root_;
std::vector<TimestampNs> SaliencyRun::stamps_;

// Saliency.source and Saliency.floor of a settings file choose the weights when the command line does not; the
// command line's (RunOptions::saliency, saliency_floor) win; a source the file names wrongly stops the run before
// any frame, naming the file and the key.
TEST_F(SaliencyRun, SettingsFileChoosesTheSourceAndTheCommandLineWins) {
  const std::string euroc = ReadFile(fs::path(ATTSLAM_IO_TEST_DATA) / "EuRoC.yaml");  // the synth camera is cam0's
  ASSERT_FALSE(euroc.empty());
  const fs::path settings = root_ / "attention.yaml";
  std::ofstream(settings) << euroc << "\nSaliency.source: \"centre\"\nSaliency.floor: 32\n";
  auto run = [&](const fs::path& out, std::optional<saliency::SaliencySpec> cli_source,
                 std::optional<double> cli_floor) {
    RunOptions o;
    o.sequence = root_ / "sequence";
    o.settings = settings;
    o.out = out;
    o.max_frames = 20;
    o.saliency = std::move(cli_source);
    o.saliency_floor = cli_floor;
    return RunSequence(o);
  };
  auto from_file = run(root_ / "settings_file", std::nullopt, std::nullopt);
  ASSERT_TRUE(from_file.ok()) << from_file.status().message();
  nlohmann::json j = nlohmann::json::parse(ReadFile(root_ / "settings_file" / "stats.json"));
  EXPECT_EQ(j["saliency"]["source"], "centre");
  EXPECT_EQ(j["saliency"]["floor"], 32.0);

  auto from_cli = run(root_ / "settings_cli", saliency::SaliencySpec{}, 100.0);
  ASSERT_TRUE(from_cli.ok()) << from_cli.status().message();
  j = nlohmann::json::parse(ReadFile(root_ / "settings_cli" / "stats.json"));
  EXPECT_EQ(j["saliency"]["source"], "none");
  EXPECT_EQ(j["saliency"]["floor"], 100.0);

  std::ofstream(settings) << euroc << "\nSaliency.source: \"gaze\"\n";
  auto bad = run(root_ / "settings_bad", std::nullopt, std::nullopt);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find(settings.string() + ": Saliency.source: "), std::string::npos)
      << bad.status().message();
  EXPECT_NE(bad.status().message().find("gaze"), std::string::npos) << bad.status().message();
}

TEST_F(SaliencyRun, PrecomputedMapsGiveTheSameRunAsTheSourceInlineAndDifferFromTheBaseline) {
  auto inline_run = Run("centre", root_ / "centre");
  ASSERT_TRUE(inline_run.ok()) << inline_run.status().message();
  auto maps_run = Run("maps:" + (root_ / "maps").string(), root_ / "maps_run");
  ASSERT_TRUE(maps_run.ok()) << maps_run.status().message();
  auto baseline = Run("none", root_ / "baseline");
  ASSERT_TRUE(baseline.ok()) << baseline.status().message();
  ASSERT_GT(inline_run->tracked_frames, 120);
  EXPECT_EQ(ReadFile(root_ / "centre" / "trajectory.txt"), ReadFile(root_ / "maps_run" / "trajectory.txt"));
  EXPECT_EQ(ReadFile(root_ / "centre" / "keyframes.txt"), ReadFile(root_ / "maps_run" / "keyframes.txt"));
  // Weights of 16/255 .. 1.06 instead of 1 move every optimum: not one pose may stay bit-equal to the baseline's.
  EXPECT_NE(ReadFile(root_ / "centre" / "trajectory.txt"), ReadFile(root_ / "baseline" / "trajectory.txt"));

  const nlohmann::json stats = nlohmann::json::parse(ReadFile(root_ / "centre" / "stats.json"));
  EXPECT_EQ(stats["saliency"]["source"], "centre");
  EXPECT_EQ(stats["saliency"]["floor"], 16.0);
  EXPECT_GT(stats["stage_time_ms"]["saliency"]["mean"].get<double>(), 0.0);
  const nlohmann::json base = nlohmann::json::parse(ReadFile(root_ / "baseline" / "stats.json"));
  EXPECT_EQ(base["saliency"]["source"], "none");
  EXPECT_EQ(base["stage_time_ms"]["saliency"]["max"].get<double>(), 0.0);
  // Every frame's weights came from its own map (age 0); the baseline has none (-1).
  for (const auto& [dir, age] : {std::pair{"centre", "0"}, std::pair{"baseline", "-1"}}) {
    std::ifstream csv(root_ / dir / "frames.csv");
    std::string line;
    std::getline(csv, line);
    const int column = Column(line, "saliency_age");
    ASSERT_GE(column, 0) << line;
    int rows = 0;
    while (std::getline(csv, line)) {
      ++rows;
      EXPECT_EQ(Field(line, column), age) << dir << ": " << line;
    }
    EXPECT_EQ(rows, static_cast<int>(stamps_.size()));
  }
}

TEST_F(SaliencyRun, AMissingMapStopsTheRunNamingTheFrameAndWritesWhatWasComputed) {
  const fs::path maps = root_ / "maps_gap";
  fs::copy(root_ / "maps", maps);
  const fs::path missing = maps / (std::to_string(stamps_[100]) + ".png");
  fs::remove(missing);
  auto r = Run("maps:" + maps.string(), root_ / "gap");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("frame 100"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find(missing.string()), std::string::npos) << r.status().message();
  std::ifstream csv(root_ / "gap" / "frames.csv");
  int rows = -1;  // header
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 100);
  EXPECT_TRUE(fs::exists(root_ / "gap" / "trajectory.txt"));
  const nlohmann::json stats = nlohmann::json::parse(ReadFile(root_ / "gap" / "stats.json"));
  EXPECT_NE(stats["input_error"].get<std::string>().find("frame 100"), std::string::npos);
}

// Two threads: the saliency stage beside mapping. Which frames get a map depends on the schedule, so the run is
// not bit-reproducible; what is fixed: it tracks, every keyframe was weighted from its own frame's map, and a
// frame's weights come from the newest map (age >= 0) once the first one exists (-1 only before it).
TEST_F(SaliencyRun, TwoThreadsWeightEveryKeyframeFromItsOwnMap) {
  auto r = Run("centre", root_ / "threaded", 16.0, 2);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GT(r->tracked_frames, 120);
  const nlohmann::json stats = nlohmann::json::parse(ReadFile(root_ / "threaded" / "stats.json"));
  const nlohmann::json& stage = stats["saliency"]["stage"];
  EXPECT_EQ(stage["keyframes_other_map"].get<int>(), 0);
  EXPECT_GE(stage["keyframes_own_map"].get<int>(), stats["keyframes"].get<int>());
  EXPECT_GE(stage["maps"].get<int>(), stage["keyframes_own_map"].get<int>() - 1);  // init: kf1 may be held
  EXPECT_GT(stats["cpu_s"]["saliency_thread"].get<double>(), 0.0);
  std::ifstream csv(root_ / "threaded" / "frames.csv");
  std::string line;
  std::getline(csv, line);
  const int age_column = Column(line, "saliency_age");
  ASSERT_GE(age_column, 0) << line;
  bool seen_map = false;
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    const int age = std::stoi(Field(line, age_column));
    if (age >= 0) seen_map = true;
    EXPECT_TRUE(seen_map ? age >= 0 : age == -1) << line;
  }
  EXPECT_EQ(rows, static_cast<int>(stamps_.size()));
}

TEST_F(SaliencyRun, TwoThreadsAMissingMapStopsTheRunNamingTheFrame) {
  const fs::path maps = root_ / "maps_tail";
  fs::copy(root_ / "maps", maps);
  for (std::size_t i = 100; i < stamps_.size(); ++i) fs::remove(maps / (std::to_string(stamps_[i]) + ".png"));
  auto r = Run("maps:" + maps.string(), root_ / "threaded_gap", 16.0, 2);
  ASSERT_FALSE(r.ok());
  const std::string& message = r.status().message();
  // The stage fails at the first map it needs at or after frame 100; tracking stops at its next frame (or the run
  // reports it at the end, when that was the last).
  const std::size_t at = message.find("frame ");
  ASSERT_NE(at, std::string::npos) << message;
  EXPECT_GE(std::stoi(message.substr(at + 6)), 100) << message;
  EXPECT_NE(message.find(maps.string()), std::string::npos) << message;
  std::ifstream csv(root_ / "threaded_gap" / "frames.csv");
  int rows = -1;  // header
  for (std::string l; std::getline(csv, l);) ++rows;
  EXPECT_GE(rows, 100);
  EXPECT_LE(rows, static_cast<int>(stamps_.size()));
  EXPECT_TRUE(fs::exists(root_ / "threaded_gap" / "stats.json"));
}

}  // namespace
}  // namespace attslam::slam
