// The entropy outputs of a whole run on the first seconds of the built-in flight (synchronous, so deterministic):
// frames.csv carries H and alpha, OUT/keyframe_entropy.csv one row per keyframe, stats.json the criterion's counts
// and beta, all consistent with each other; veto and trigger change the keyframes in the direction they should.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/slam/run.h"
#include "runtime/synth/synthesize.h"

namespace attslam::slam {
namespace {

namespace fs = std::filesystem;

using Row = std::map<std::string, std::string>;

// A CSV file (no quoting) as rows keyed by the header's names.
std::vector<Row> ReadCsv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> names;
  std::vector<Row> rows;
  std::string line;
  for (bool header = true; std::getline(in, line); header = false) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    if (header) {
      names = fields;
      continue;
    }
    EXPECT_EQ(fields.size(), names.size()) << p << ": " << line;
    Row row;
    for (std::size_t i = 0; i < names.size() && i < fields.size(); ++i) row[names[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

class EntropyRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs every test of this suite as its own process.
    root_ = fs::path(::testing::TempDir()) / ("attslam_entropy_run_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    synth::SynthOptions o;
    o.out = root_ / "sequence";
    o.duration_s = kFrames / 20.0 - 0.01;  // the built-in flight: initialises within the first second
    ASSERT_TRUE(synth::Synthesize(o).ok());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  static fs::path Run(const std::string& name, EntropyMode mode, std::optional<double> threshold = std::nullopt) {
    RunOptions o;
    o.sequence = root_ / "sequence";
    o.out = root_ / name;
    o.threads = 1;
    o.entropy.mode = mode;
    o.entropy.threshold = threshold;
    const Result<RunSummary> r = RunSequence(o);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return o.out;
  }
  static constexpr int kFrames = 80;
  static fs::path root_;
};
fs::path EntropyRun::root_;

TEST_F(EntropyRun, FramesSidecarAndStatsCarryConsistentEntropies) {
  const fs::path out = Run("off", EntropyMode::kOff);
  const std::vector<Row> frames = ReadCsv(out / "frames.csv");
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  ASSERT_TRUE(frames[0].count("entropy_h") && frames[0].count("entropy_alpha"));
  int tracked = 0, ones = 0;
  bool after_keyframe = false;
  std::map<std::string, std::string> h_of_frame;
  for (const Row& f : frames) {
    if (f.at("tracked") == "0") {
      EXPECT_EQ(f.at("entropy_h"), "") << f.at("index");
      EXPECT_EQ(f.at("entropy_alpha"), "") << f.at("index");
      continue;
    }
    ++tracked;
    ASSERT_NE(f.at("entropy_h"), "") << "tracked frame " << f.at("index");
    h_of_frame[f.at("index")] = f.at("entropy_h");
    // A well-constrained pose: hundreds of inliers at about a pixel give ln|Sigma| ~ -100, H ~ -40 nats.
    EXPECT_LT(std::stod(f.at("entropy_h")), -20.0) << f.at("index");
    if (f.at("method") == "init") {
      EXPECT_EQ(f.at("entropy_alpha"), "");  // the keyframe itself: no k+1 yet
    } else if (after_keyframe) {
      EXPECT_EQ(f.at("entropy_alpha"), "1.000000") << "the first frame after a keyframe, " << f.at("index");
      ++ones;
    } else {
      ASSERT_NE(f.at("entropy_alpha"), "") << f.at("index");
    }
    after_keyframe = f.at("keyframe") == "1";
  }
  EXPECT_GE(tracked, kFrames / 2);
  EXPECT_GE(ones, 2);

  // The sidecar: every keyframe mapping received, in order; keyframe 0 (the origin) without a covariance, every
  // other with that of its own frame, and H = 3 (1 + ln 2 pi) + 0.5 ln|Sigma|.
  const std::vector<Row> kfs = ReadCsv(out / "keyframe_entropy.csv");
  ASSERT_GE(kfs.size(), 3u);
  EXPECT_EQ(kfs[0].at("keyframe_id"), "0");
  EXPECT_EQ(kfs[0].at("log_det_covariance"), "");
  EXPECT_EQ(kfs[0].at("entropy_nats"), "");
  double sum_ln = 0;
  for (std::size_t i = 1; i < kfs.size(); ++i) {
    EXPECT_EQ(kfs[i].at("keyframe_id"), std::to_string(i));
    ASSERT_NE(kfs[i].at("log_det_covariance"), "") << i;
    const double ln = std::stod(kfs[i].at("log_det_covariance"));
    EXPECT_NEAR(std::stod(kfs[i].at("entropy_nats")), 8.513631199 + 0.5 * ln, 2e-6);
    EXPECT_EQ(kfs[i].at("entropy_nats"), h_of_frame[kfs[i].at("frame_index")]) << "keyframe " << i;
    sum_ln += ln;
  }
  const nlohmann::json stats = ReadJson(out / "stats.json");
  const nlohmann::json& e = stats.at("entropy");
  EXPECT_EQ(e.at("mode"), "off");
  EXPECT_EQ(e.at("threshold"), 0.9);
  EXPECT_EQ(e.at("vetoed"), 0);
  EXPECT_EQ(e.at("triggered"), 0);
  const int n = static_cast<int>(kfs.size()) - 1;
  EXPECT_EQ(e.at("keyframes_with_covariance"), n);
  EXPECT_NEAR(e.at("beta_log_det_mean").get<double>(), sum_ln / n, 1e-5);
  EXPECT_NEAR(e.at("beta").get<double>(), -0.5 * sum_ln / n / std::numbers::ln10, 1e-5);
  EXPECT_GT(e.at("beta").get<double>(), 0.0);
  EXPECT_NE(e.at("beta_reading").get<std::string>().find("-0.5 log10|Sigma|"), std::string::npos);
  // keyframes in stats.json are those left after culling; the sidecar has every one made.
  EXPECT_EQ(stats.at("mapping").at("keyframes_inserted").get<int>(), static_cast<int>(kfs.size()));

  // Between keyframes ORB-SLAM's rules keep alpha near 1 here (a keyframe every few frames), so the paper's veto
  // blocks keyframes, and a trigger needs a threshold just below 1 to find a frame ORB-SLAM passed over.
  const nlohmann::json veto = ReadJson(Run("veto", EntropyMode::kVeto) / "stats.json");
  const nlohmann::json trigger = ReadJson(Run("trigger", EntropyMode::kTrigger, 0.995) / "stats.json");
  EXPECT_EQ(veto.at("entropy").at("mode"), "veto");
  EXPECT_GT(veto.at("entropy").at("vetoed").get<int>(), 0);
  EXPECT_EQ(veto.at("entropy").at("triggered"), 0);
  const int inserted = stats.at("mapping").at("keyframes_inserted").get<int>();
  EXPECT_LT(veto.at("mapping").at("keyframes_inserted").get<int>(), inserted);
  EXPECT_EQ(trigger.at("entropy").at("mode"), "trigger");
  EXPECT_EQ(trigger.at("entropy").at("threshold"), 0.995);
  EXPECT_EQ(trigger.at("entropy").at("vetoed"), 0);
  EXPECT_GT(trigger.at("entropy").at("triggered").get<int>(), 0);
  EXPECT_EQ(veto.at("tracked_frames"), stats.at("tracked_frames"));
  EXPECT_EQ(trigger.at("tracked_frames"), stats.at("tracked_frames"));
}

}  // namespace
}  // namespace attslam::slam
