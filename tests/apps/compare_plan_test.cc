// MakeComparePlan on a five-frame rendered sequence: the configurations, labels and folders it plans, the command
// line of one run, and every bad value it rejects before a run starts, with the flag it names.
#include "runtime/apps/compare_plan.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "runtime/apps/model_files.h"
#include "runtime/synth/synthesize.h"

namespace attslam::cli {
namespace {

namespace fs = std::filesystem;

TEST(ComparePlanText, SplitList) {
  EXPECT_EQ(SplitList("none,salnavnet"), (std::vector<std::string>{"none", "salnavnet"}));
  EXPECT_EQ(SplitList(" none , centre "), (std::vector<std::string>{"none", "centre"}));
  EXPECT_EQ(SplitList("off"), (std::vector<std::string>{"off"}));
  EXPECT_EQ(SplitList("a,,b"), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(SplitList("a,"), (std::vector<std::string>{"a", ""}));
  EXPECT_EQ(SplitList(""), (std::vector<std::string>{}));
}

TEST(ComparePlanText, FolderNameAndSequenceLabels) {
  EXPECT_EQ(FolderName("maps:out/v1 maps"), "maps_out_v1_maps");
  EXPECT_EQ(FolderName("salnavnet-f32"), "salnavnet-f32");
  EXPECT_EQ(SequenceLabels({"/data/V1_01_easy", "/data/MH_01_easy/", "/other/V1_01_easy", "./x/../V1_01_easy"}),
            (std::vector<std::string>{"V1_01_easy", "MH_01_easy", "V1_01_easy-2", "V1_01_easy-3"}));
  EXPECT_EQ(SequenceLabels({"/"}), (std::vector<std::string>{"sequence"}));
  EXPECT_EQ(SequenceLabels({"a/seq-2", "b/seq", "c/seq"}), (std::vector<std::string>{"seq-2", "seq", "seq-3"}));
}

class ComparePlanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::path(::testing::TempDir()) / ("attslam_compare_plan_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    synth::SynthOptions o;
    o.out = root_ / "seq";
    o.duration_s = 0.2;  // 5 frames
    o.texture_size = 256;
    ASSERT_TRUE(synth::Synthesize(o).ok());
    fs::create_directories(root_ / "maps dir");
    fs::create_directories(root_ / "no_models");
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  static CompareOptions Options() {
    CompareOptions o;
    o.sequences = {root_ / "seq"};
    o.out = root_ / "out";
    o.model_dir = DefaultModelDir();
    o.sources = "none,centre";
    o.entropy = "off";
    return o;
  }
  // The error of a plan that must fail, with its code.
  static Status Error(const CompareOptions& o) {
    Result<ComparePlan> p = MakeComparePlan(o);
    return p.ok() ? Status::Ok() : p.status();
  }
  static fs::path root_;
};
fs::path ComparePlanTest::root_;

TEST_F(ComparePlanTest, ConfigurationsAreEverySourceWithEveryEntropyMode) {
  CompareOptions o = Options();
  o.sources = "none,maps:" + (root_ / "maps dir").string();
  o.entropy = "off,veto";
  o.sequences = {root_ / "seq", root_ / "seq"};
  Result<ComparePlan> p = MakeComparePlan(o);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  const std::string maps = "maps:" + (root_ / "maps dir").string();
  EXPECT_EQ(p->table.configs,
            (std::vector<eval::CompareConfig>{{"none", "off"}, {"none", "veto"}, {maps, "off"}, {maps, "veto"}}));
  ASSERT_EQ(p->config_dirs.size(), 4u);
  EXPECT_EQ(p->config_dirs[0], "none_off");
  EXPECT_EQ(p->config_dirs[3], FolderName(maps) + "_veto");
  EXPECT_EQ(p->table.sequences, (std::vector<std::string>{"seq", "seq-2"}));
  EXPECT_EQ(p->sequence_dirs, o.sequences);
  EXPECT_TRUE(p->table.runs.empty());
}

TEST_F(ComparePlanTest, RunArgumentsPassOnlyWhatWasGiven) {
  CompareOptions o = Options();
  o.threads = 1;
  EXPECT_EQ(RunArguments(o, "/s", "/o/run0", {"none", "off"}),
            (std::vector<std::string>{"run", "/s", "--out", "/o/run0", "--threads", "1", "--saliency", "none"}));
  o.floor = 32.5;
  o.max_frames = 120;
  o.pass_model_dir = true;
  o.model_dir = "/models";
  o.settings = "/cfg.yaml";
  EXPECT_EQ(RunArguments(o, "/s", "/o/run1", {"centre", "veto"}),
            (std::vector<std::string>{"run", "/s", "--out", "/o/run1", "--threads", "1", "--saliency", "centre",
                                      "--entropy", "veto", "--saliency-floor", "32.5", "--model-dir", "/models",
                                      "--config", "/cfg.yaml", "--max-frames", "120"}));
}

TEST_F(ComparePlanTest, MalformedValuesNameTheirFlag) {
  const auto expect_invalid = [](const CompareOptions& o, const std::string& words) {
    const Status st = Error(o);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << st.ToString();
    EXPECT_NE(st.message().find(words), std::string::npos) << st.message();
  };
  CompareOptions o = Options();
  o.sources = "none,salience";
  expect_invalid(o, "--sources");
  expect_invalid(o, "salience");
  o.sources = "none,,centre";
  expect_invalid(o, "--sources: an empty item");
  o.sources = "none,centre,none";
  expect_invalid(o, "--sources: 'none' is listed twice");
  o = Options();
  o.entropy = "off,vetoo";
  expect_invalid(o, "--entropy: expected a list of off, veto, trigger, both; got 'vetoo'");
  o.entropy = "veto,veto";
  expect_invalid(o, "--entropy: 'veto' is listed twice");
  o = Options();
  o.runs = 0;
  expect_invalid(o, "--runs: expected at least 1, got 0");
  o = Options();
  o.threads = 3;
  expect_invalid(o, "--threads: expected 1 or 2, got 3");
  o = Options();
  o.max_frames = 0;
  expect_invalid(o, "--max-frames");
  o = Options();
  o.floor = 300;
  expect_invalid(o, "--saliency-floor");
  // A malformed flag is reported before a missing sequence.
  o = Options();
  o.sequences = {root_ / "absent"};
  o.entropy = "sometimes";
  expect_invalid(o, "--entropy");
}

TEST_F(ComparePlanTest, WhatTheCommandLineNamesMustExist) {
  CompareOptions o = Options();
  o.sequences = {root_ / "seq", root_ / "absent"};
  Status st = Error(o);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(st.message().find("sequence folder " + (root_ / "absent").string() + " does not exist"), std::string::npos)
      << st.message();
  o.sequences = {root_ / "maps dir"};  // a folder, but not a sequence
  EXPECT_FALSE(Error(o).ok());
  EXPECT_NE(Error(o).code(), StatusCode::kInvalidArgument);
  o = Options();
  o.sources = "none,salnavnet";
  o.model_dir = root_ / "no_models";
  st = Error(o);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(st.message().find((root_ / "no_models" / "salnavnet_lite_int8.safetensors").string()), std::string::npos)
      << st.message();
  o.sources = "maps:" + (root_ / "no_maps").string();
  st = Error(o);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(st.message().find("no folder"), std::string::npos) << st.message();
  o = Options();
  o.sources = "none,salnavnet,salnavnet-f32";  // the shipped model files
  EXPECT_TRUE(MakeComparePlan(o).ok()) << Error(o).ToString();
}

}  // namespace
}  // namespace attslam::cli
