// `attslam model` in-process: quantise a small random f32 model on written PNG frames, reload the int8 result, and
// the exit codes of bad invocations.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/cnn/model_file.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/io/image.h"

namespace attslam::cli {
namespace {

namespace cnn = kernels::cnn;
namespace fs = std::filesystem;

int RunModelCli(const std::vector<std::string>& argv) {
  return RunModel(argv);
}

TEST(ModelCli, QuantizesOnAFolderOfFramesAndReportsInfo) {
  const fs::path dir = fs::path(::testing::TempDir()) / "attslam_model_cli";
  fs::remove_all(dir);
  fs::create_directories(dir / "frames");
  cnn::NetworkConfig c;
  c.height = 32, c.width = 48, c.width_multiplier = 0.125f;
  const std::string f32 = (dir / "f32.safetensors").string(), q8 = (dir / "q8.safetensors").string();
  ASSERT_TRUE(cnn::SaveModelF32(f32, c, cnn::RandomNetworkWeights(c, 7)).ok());
  cv::RNG rng(3);
  for (int i = 0; i < 3; ++i) {
    cv::Mat img(40, 60, CV_8UC3);  // not the network size: the command resizes
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    ASSERT_TRUE(io::WritePng(dir / "frames" / ("f" + std::to_string(i) + ".png"), img).ok());
  }
  EXPECT_EQ(RunModelCli({"info", f32}), kExitOk);
  EXPECT_EQ(RunModelCli({"quantize", f32, "--calib", (dir / "frames").string(), "--out", q8}), kExitOk);
  const auto m = cnn::LoadModelQ8(q8);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_TRUE(m->ranges.has_value());
  for (int i = 0; i + 1 < cnn::kNumConvs; ++i) EXPECT_GT(m->ranges->max_out[i], 0.0f) << i;
  EXPECT_EQ(m->config.width, 48);
  EXPECT_EQ(RunModelCli({"info", q8, "--json"}), kExitOk);

  EXPECT_EQ(RunModelCli({"quantize", q8, "--calib", (dir / "frames").string(), "--out", q8 + "2"}), kExitFailure);
  EXPECT_EQ(RunModelCli({"quantize", f32, "--out", q8}), kExitUsage);
  EXPECT_EQ(RunModelCli({"quantize", f32, "--calib", (dir / "none").string(), "--out", q8}), kExitFailure);
  EXPECT_EQ(RunModelCli({"inspect", f32}), kExitUsage);
  EXPECT_EQ(RunModelCli({"info", (dir / "absent.safetensors").string()}), kExitFailure);
  fs::remove_all(dir);
}

TEST(ModelCli, ComparesTwoModelsAndEvaluatesOnASplit) {
  // A tiny dataset in the layout of ../shared/data/saliency: one image with a density and a fixation map.
  const fs::path dir = fs::path(::testing::TempDir()) / "attslam_model_cli_eval";
  fs::remove_all(dir);
  fs::create_directories(dir / "data" / "scene500" / "stimuli");
  fs::create_directories(dir / "frames");
  cnn::NetworkConfig c;
  c.height = 32, c.width = 48, c.width_multiplier = 0.125f;
  const std::string f32 = (dir / "f32.safetensors").string(), other = (dir / "other.safetensors").string();
  ASSERT_TRUE(cnn::SaveModelF32(f32, c, cnn::RandomNetworkWeights(c, 7)).ok());
  ASSERT_TRUE(cnn::SaveModelF32(other, c, cnn::RandomNetworkWeights(c, 8)).ok());
  cv::RNG rng(5);
  for (int i = 0; i < 3; ++i) {
    cv::Mat img(50, 70, CV_8UC3);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    ASSERT_TRUE(io::WritePng(dir / "frames" / ("f" + std::to_string(i) + ".png"), img).ok());
  }
  const fs::path scene = dir / "data" / "scene500";
  cv::Mat img(60, 80, CV_8UC3), density(60, 80, CV_8UC1, cv::Scalar(0)), fix(60, 80, CV_8UC1, cv::Scalar(0));
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) density.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x + y) % 200 + 20);
  fix.at<std::uint8_t>(30, 40) = 255, fix.at<std::uint8_t>(10, 70) = 255;
  ASSERT_TRUE(io::WritePng(scene / "stimuli" / "001.png", img).ok());
  ASSERT_TRUE(io::WritePng(scene / "density.png", density).ok());
  ASSERT_TRUE(io::WritePng(scene / "fix.png", fix).ok());
  const fs::path split = dir / "split.csv";
  {
    std::FILE* f = std::fopen(split.string().c_str(), "w");
    std::fputs("dataset,image,map,fixations,split\nscene500,stimuli/001.png,density.png,fix.png,val\n", f);
    std::fclose(f);
  }
  const std::string data = (dir / "data").string();
  EXPECT_EQ(RunModelCli({"compare", f32, other, "--frames", (dir / "frames").string()}), kExitOk);
  EXPECT_EQ(RunModelCli({"eval", f32, "--data", data, "--split", split.string(), "--json"}), kExitOk);
  EXPECT_EQ(RunModelCli({"eval", f32, "--data", data}), kExitUsage);  // no --split
  EXPECT_EQ(RunModelCli({"eval", f32, "--data", data, "--split", split.string(), "--isa", "sse9"}), kExitUsage);
  EXPECT_EQ(RunModelCli({"eval", f32, "--data", data, "--split", (dir / "none.csv").string()}), kExitFailure);
  EXPECT_EQ(RunModelCli({"eval", f32, "--data", (dir / "elsewhere").string(), "--split", split.string()}),
            kExitFailure);  // the listed image does not exist under that root
  EXPECT_EQ(RunModelCli({"compare", f32, "--frames", (dir / "frames").string()}), kExitUsage);  // one model
  EXPECT_EQ(RunModelCli({"compare", f32, other}), kExitUsage);                                  // no --frames
  EXPECT_EQ(RunModelCli({"info", f32, other}), kExitUsage);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace attslam::cli
