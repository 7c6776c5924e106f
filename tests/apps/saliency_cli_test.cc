// `attslam saliency` in-process on five rendered frames: one map per frame named by its timestamp, overlays when
// asked, maps that maps:DIR reads back equal to the source's own output, and the bad-input exits.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "runtime/apps/commands.h"
#include "runtime/io/sequence.h"
#include "runtime/saliency/map_directory.h"
#include "runtime/saliency/saliency_source.h"
#include "runtime/synth/synthesize.h"

namespace attslam::cli {
namespace {

namespace fs = std::filesystem;

struct Captured {
  int code;
  std::string out, err;
};

Captured RunCommand(const std::vector<std::string>& argv) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  Captured c;
  c.code = RunSaliency(argv);
  c.out = ::testing::internal::GetCapturedStdout();
  c.err = ::testing::internal::GetCapturedStderr();
  return c;
}

class SaliencyCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs every test of this suite as its own process, two at a time.
    root_ = fs::path(::testing::TempDir()) / ("attslam_saliency_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    synth::SynthOptions o;
    o.out = root_ / "sequence";
    o.duration_s = 0.2;  // 5 frames at 20 Hz (both ends included)
    o.texture_size = 256;
    ASSERT_TRUE(synth::Synthesize(o).ok());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  static fs::path root_;
};
fs::path SaliencyCommand::root_;

TEST_F(SaliencyCommand, WritesOneMapAndOneOverlayPerFrameThatMapsDirReadsBack) {
  const fs::path out = root_ / "maps_centre";
  const Captured c = RunCommand({(root_ / "sequence").string(), "--out", out.string(), "--source", "centre", "--overlay"});
  ASSERT_EQ(c.code, 0) << c.err;
  auto sequence = io::OpenSequence(root_ / "sequence");
  ASSERT_TRUE(sequence.ok());
  ASSERT_EQ(sequence->frames.size(), 5u);
  EXPECT_NE(c.out.find("5 of 5 maps"), std::string::npos) << c.out;
  auto maps = saliency::MapDirectorySaliency::Open(out);
  ASSERT_TRUE(maps.ok());
  saliency::CenterBiasSaliency centre;
  for (std::size_t i = 0; i < 5; ++i) {
    const TimestampNs stamp = sequence->frames[i].t_ns;
    const cv::Mat frame = *sequence->LoadImage(i);
    cv::Mat expected, read;
    ASSERT_TRUE(centre.Predict(frame, expected).ok());
    ASSERT_TRUE((*maps)->PredictAt(frame, stamp, read).ok()) << stamp;
    EXPECT_EQ(cv::norm(read, expected, cv::NORM_INF), 0.0) << "frame " << i;
    const cv::Mat overlay = cv::imread((out / "overlay" / (std::to_string(stamp) + ".jpg")).string());
    ASSERT_FALSE(overlay.empty());
    EXPECT_EQ(overlay.type(), CV_8UC3);
    EXPECT_EQ(overlay.size(), frame.size());
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 6);  // 5 maps + overlay/
}

TEST_F(SaliencyCommand, ShippedInt8SalNavNetIsTheDefaultSource) {
  const fs::path out = root_ / "maps_salnavnet";
  const Captured c = RunCommand({(root_ / "sequence").string(), "--out", out.string(), "--json"});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("\"maps_written\": 5"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("int8"), std::string::npos) << c.out;
  for (const auto& e : fs::directory_iterator(out)) {
    const cv::Mat m = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(m.type(), CV_8UC1) << e.path();
    double lo = 0, hi = 0;
    cv::minMaxLoc(m, &lo, &hi);
    EXPECT_EQ(lo, 0.0);  // min-max normalised
    EXPECT_EQ(hi, 255.0);
  }
}

TEST_F(SaliencyCommand, BadInputIsAClearErrorAndKeepsTheMapsBeforeIt) {
  EXPECT_EQ(RunCommand({(root_ / "nope").string(), "--out", (root_ / "x").string()}).code, 1);
  Captured c = RunCommand({(root_ / "sequence").string(), "--out", (root_ / "x").string(), "--source", "gaze"});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("--source"), std::string::npos) << c.err;
  c = RunCommand({(root_ / "sequence").string(), "--out", (root_ / "x").string(), "--model-dir", "/nowhere"});
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find("/nowhere/salnavnet_lite_int8.safetensors"), std::string::npos) << c.err;

  // Frame 2's image truncated: frames 0 and 1 keep their maps, the error names frame 2.
  const fs::path broken = root_ / "broken";
  fs::copy(root_ / "sequence", broken, fs::copy_options::recursive);
  auto sequence = io::OpenSequence(broken);
  ASSERT_TRUE(sequence.ok());
  const fs::path image = sequence->frames[2].path;
  const auto size = fs::file_size(image);
  fs::resize_file(image, size / 3);
  const fs::path out = root_ / "maps_broken";
  c = RunCommand({broken.string(), "--out", out.string(), "--source", "centre"});
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find("frame 2"), std::string::npos) << c.err;
  EXPECT_TRUE(fs::exists(out / (std::to_string(sequence->frames[0].t_ns) + ".png")));
  EXPECT_TRUE(fs::exists(out / (std::to_string(sequence->frames[1].t_ns) + ".png")));
  EXPECT_FALSE(fs::exists(out / (std::to_string(sequence->frames[2].t_ns) + ".png")));
}

}  // namespace
}  // namespace attslam::cli
