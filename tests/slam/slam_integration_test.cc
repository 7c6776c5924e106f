// Whole-system runs on sequences rendered on the fly (runtime/synth): initialisation, tracking ratio, accuracy,
// determinism of the synchronous mode, the threaded mode, recovery after a blackout, and bad input.
// Thresholds are what the SLAM issue asks on full-length sequences, applied to ~300 frames of the built-in flight.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "runtime/slam/run.h"
#include "runtime/synth/synthesize.h"

namespace attslam::slam {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 300;  // 15 s at 20 Hz

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("attslam_slam_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// The first 15 s of the built-in flight (it moves from the first frame).
fs::path Render(const fs::path& dir, std::uint64_t seed = 1) {
  synth::SynthOptions o;
  o.out = dir / "sequence";
  o.seed = seed;
  o.duration_s = kFrames / 20.0 - 0.01;
  const Result<synth::SynthResult> r = synth::Synthesize(o);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return o.out;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class SlamRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(TempDir("suite"));
    sequence_ = new fs::path(Render(*root_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
    delete sequence_;
  }
  static RunOptions Options(const std::string& out, int threads) {
    RunOptions o;
    o.sequence = *sequence_;
    o.out = *root_ / out;
    o.threads = threads;
    return o;
  }
  static fs::path* root_;
  static fs::path* sequence_;
};
fs::path* SlamRun::root_ = nullptr;
fs::path* SlamRun::sequence_ = nullptr;

TEST_F(SlamRun, SynchronousInitialisesTracksAccuratelyAndIsDeterministic) {
  const Result<RunSummary> a = RunSequence(Options("sync_a", 1));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->frames, kFrames);
  ASSERT_GE(a->initialized_at_frame, 0);
  EXPECT_LT(a->initialized_at_s, 2.0);  // the flight moves from its first frame
  EXPECT_GE(a->tracked_ratio_after_init, 0.97);
  EXPECT_EQ(a->resets, 0);
  EXPECT_GE(a->keyframes, 5);
  EXPECT_GE(a->map_points, 500);
  ASSERT_TRUE(a->ate_rmse_m.has_value());
  // The room is ~5 m across; ORB-SLAM reaches centimetres on EuRoC. Measured here: ~2 mm.
  EXPECT_LT(*a->ate_rmse_m, 0.02);

  const Result<RunSummary> b = RunSequence(Options("sync_b", 1));
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  const fs::path out_a = *root_ / "sync_a", out_b = *root_ / "sync_b";
  EXPECT_EQ(ReadFile(out_a / "trajectory.txt"), ReadFile(out_b / "trajectory.txt"));
  EXPECT_EQ(ReadFile(out_a / "keyframes.txt"), ReadFile(out_b / "keyframes.txt"));
  EXPECT_EQ(a->map_points, b->map_points);
  EXPECT_EQ(a->keyframes, b->keyframes);

  // The outputs are complete and consistent with the summary.
  const nlohmann::json stats = nlohmann::json::parse(ReadFile(out_a / "stats.json"));
  EXPECT_EQ(stats["frames"].get<int>(), kFrames);
  EXPECT_EQ(stats["tracked_frames"].get<std::int64_t>(), a->tracked_frames);
  EXPECT_NEAR(stats["tracking_time_ms"]["mean"].get<double>() * kFrames,
              stats["tracking_time_ms"]["total"].get<double>(), 1e-6 * kFrames);
  EXPECT_TRUE(stats["ate"].contains("rmse_m"));
  std::ifstream csv(out_a / "frames.csv");
  std::string line;
  int rows = -1;  // header
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, kFrames);
  std::ifstream traj(out_a / "trajectory.txt");
  int poses = 0;
  while (std::getline(traj, line)) poses += !line.empty() && line[0] != '#';
  EXPECT_EQ(poses, a->tracked_frames);
}

TEST_F(SlamRun, TwoThreadsTrackAsWell) {
  const Result<RunSummary> r = RunSequence(Options("threads", 2));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_GE(r->initialized_at_frame, 0);
  EXPECT_GE(r->tracked_ratio_after_init, 0.97);
  EXPECT_EQ(r->resets, 0);
  ASSERT_TRUE(r->ate_rmse_m.has_value());
  EXPECT_LT(*r->ate_rmse_m, 0.02);
}

TEST_F(SlamRun, RecoversAfterABlackoutAndSaysSo) {
  // Frames 150..169 (1 s) replaced by a uniform grey image: no features, tracking is lost.
  const fs::path copy = *root_ / "blackout";
  fs::copy(*sequence_, copy, fs::copy_options::recursive);
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(copy / "mav0" / "cam0" / "data")) images.push_back(e.path());
  std::sort(images.begin(), images.end());
  ASSERT_EQ(images.size(), static_cast<std::size_t>(kFrames));
  const cv::Mat grey(480, 752, CV_8UC1, cv::Scalar(128));
  for (int i = 150; i < 170; ++i) ASSERT_TRUE(cv::imwrite(images[i].string(), grey));

  RunOptions o = Options("blackout_out", 1);
  o.sequence = copy;
  const Result<RunSummary> r = RunSequence(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const nlohmann::json stats = nlohmann::json::parse(r->stats_json);
  EXPECT_GE(stats["lost_frames"].get<int>(), 20);
  EXPECT_GE(r->recoveries + r->resets, 1) << stats.dump(2);
  // Tracking is back for most of the frames after the blackout.
  std::ifstream csv(o.out / "frames.csv");
  std::string line;
  std::getline(csv, line);
  int tracked_after = 0, after = 0;
  for (int i = 0; std::getline(csv, line); ++i) {
    if (i < 170) continue;
    ++after;
    std::stringstream ss(line);
    std::string field;
    for (int f = 0; f < 4; ++f) std::getline(ss, field, ',');
    tracked_after += field == "1";
  }
  EXPECT_EQ(after, kFrames - 170);
  EXPECT_GE(tracked_after, after * 6 / 10) << stats.dump(2);
}

TEST_F(SlamRun, StopFlagEndsTheRunAndStillWritesEverything) {
  std::atomic<bool> stop{false};
  RunOptions o = Options("stopped", 1);
  const Result<RunSummary> r = RunSequence(o, &stop, [&](std::int64_t done, std::int64_t) {
    if (done == 100) stop = true;
  });
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->stopped);
  EXPECT_EQ(r->frames, 100);
  for (const char* f : {"trajectory.txt", "keyframes.txt", "frames.csv", "stats.json"}) {
    EXPECT_TRUE(fs::exists(o.out / f)) << f;
  }
  EXPECT_TRUE(nlohmann::json::parse(ReadFile(o.out / "stats.json"))["stopped_early"].get<bool>());
}

// Bad input: each is a clear error naming what is wrong.
// The realistic built-in flight (attslam synth --realistic, as `attslam run` renders it): repeated bricks, tiles and
// panels, exposure steps, 6 ms motion blur, noise 3, and its first 15 s: 5 s shaken in the hand, 4 s standing
// still, then the take-off, where a map built during the shake can lose its scale. The bounds for an easy
// sequence: ATE <= 0.05 m, >= 90 % of the frames tracked after initialisation, window scales within 1.3x.
TEST(SlamRealistic, HandHeldStartStandStillAndTakeOffKeepTheScale) {
  const fs::path dir = TempDir("realistic");
  synth::SynthOptions so;
  so.out = dir / "sequence";
  so.seed = 1;
  synth::UseRealistic(&so);
  so.duration_s = kFrames / 20.0 - 0.01;
  const Result<synth::SynthResult> rendered = synth::Synthesize(so);
  ASSERT_TRUE(rendered.ok()) << rendered.status().ToString();
  ASSERT_EQ(rendered->frames, static_cast<std::size_t>(kFrames));
  for (const int threads : {1, 2}) {
    RunOptions o;
    o.sequence = so.out;
    o.out = dir / ("out" + std::to_string(threads));
    o.threads = threads;
    const Result<RunSummary> r = RunSequence(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->frames, kFrames);
    ASSERT_GE(r->initialized_at_frame, 0) << threads << " threads";
    EXPECT_GE(r->tracked_ratio_after_init, 0.9) << threads << " threads";
    ASSERT_TRUE(r->ate_rmse_m.has_value());
    EXPECT_LE(*r->ate_rmse_m, 0.05) << threads << " threads";
    // 15 s hold two 10 s windows; the first counts when the shake moved the camera 1 m, the second holds the
    // take-off. At least one of them must count and none may be off by more than 1.3x.
    ASSERT_TRUE(r->window_scale_ratio.has_value()) << threads << " threads";
    EXPECT_LE(*r->window_scale_ratio, 1.3) << threads << " threads";
    EXPECT_EQ(r->resets, 0) << threads << " threads";
  }
  fs::remove_all(dir);
}

class SlamBadInput : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir_); }
  // A minimal EuRoC folder: sensor.yaml copied from a rendered sequence and `n` images of size w x h.
  fs::path MakeEuroc(int n, int w, int h, bool with_sensor) {
    synth::SynthOptions so;
    so.out = dir_ / "rendered";
    so.duration_s = 0.1;
    EXPECT_TRUE(synth::Synthesize(so).ok());
    const fs::path root = dir_ / "seq";
    fs::create_directories(root / "mav0" / "cam0" / "data");
    if (with_sensor) fs::copy_file(so.out / "mav0" / "cam0" / "sensor.yaml", root / "mav0" / "cam0" / "sensor.yaml");
    std::ofstream csv(root / "mav0" / "cam0" / "data.csv");
    csv << "#timestamp [ns],filename\n";
    for (int i = 0; i < n; ++i) {
      const std::string name = std::to_string(1000000000LL + 50000000LL * i) + ".png";
      csv << (1000000000LL + 50000000LL * i) << "," << name << "\n";
      cv::imwrite((root / "mav0" / "cam0" / "data" / name).string(), cv::Mat(h, w, CV_8UC1, cv::Scalar(i)));
    }
    return root;
  }
  Result<RunSummary> Run(const fs::path& seq) {
    RunOptions o;
    o.sequence = seq;
    o.out = dir_ / "out";
    return RunSequence(o);
  }
  fs::path dir_;
};

TEST_F(SlamBadInput, FolderWithoutImages) {
  const Result<RunSummary> r = Run(MakeEuroc(0, 752, 480, true));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no images"), std::string::npos) << r.status().message();
}

TEST_F(SlamBadInput, MissingCalibration) {
  const Result<RunSummary> r = Run(MakeEuroc(3, 752, 480, false));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("sensor.yaml"), std::string::npos) << r.status().message();
}

TEST_F(SlamBadInput, ImageSizeDoesNotMatchTheCalibration) {
  const Result<RunSummary> r = Run(MakeEuroc(3, 640, 480, true));
  ASSERT_FALSE(r.ok());
  const std::string& m = r.status().message();
  EXPECT_NE(m.find("640"), std::string::npos) << m;
  EXPECT_NE(m.find("752"), std::string::npos) << m;
  // What was computed before the bad frame is still written.
  EXPECT_TRUE(fs::exists(dir_ / "out" / "stats.json") || m.find("frame 0") != std::string::npos) << m;
}

TEST_F(SlamBadInput, NotASequence) {
  const Result<RunSummary> r = Run(dir_ / "does_not_exist");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("does_not_exist"), std::string::npos) << r.status().message();
}

}  // namespace
}  // namespace attslam::slam
