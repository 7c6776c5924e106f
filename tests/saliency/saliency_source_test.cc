// Saliency sources: frame handling, map conventions and errors, on the shipped lite SalNavNet models and the two
// classical baselines; the split reader's errors. Real-data checks are in saliency_data_test.cc.
#include "runtime/saliency/saliency_source.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include <opencv2/imgproc.hpp>

#include "runtime/eval/saliency_eval.h"
#include "runtime/eval/saliency_metrics.h"

namespace attslam::saliency {
namespace {

namespace fs = std::filesystem;

const std::string kModelDir = ATTSLAM_SOURCE_DIR "/quantized_models/salnavnet";
const std::string kLiteF32 = kModelDir + "/salnavnet_lite_f32.safetensors";
const std::string kLiteInt8 = kModelDir + "/salnavnet_lite_int8.safetensors";

cv::Mat Textured(int h, int w) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool disc = (x - 0.3 * w) * (x - 0.3 * w) + (y - 0.6 * h) * (y - 0.6 * h) < 0.01 * w * w;
      img.at<cv::Vec3b>(y, x) = disc ? cv::Vec3b(30, 220, 250) : cv::Vec3b((x * 7) % 90, (y * 5) % 80, 100);
    }
  }
  return img;
}

void ExpectFullRangeMap(const cv::Mat& map, cv::Size size) {
  ASSERT_EQ(map.type(), CV_8UC1);
  ASSERT_EQ(map.size(), size);
  double lo = 0, hi = 0;
  cv::minMaxLoc(map, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 255.0);
}

TEST(SaliencySources, MapsHaveTheFrameSizeAndTheFullRange) {
  auto net = SalNavNetSaliency::Load(kLiteInt8);
  ASSERT_TRUE(net.ok()) << net.status().message();
  CenterBiasSaliency centre;
  SpectralResidualSaliency spectral;
  for (SaliencySource* s : {static_cast<SaliencySource*>(net->get()), static_cast<SaliencySource*>(&centre),
                            static_cast<SaliencySource*>(&spectral)}) {
    SCOPED_TRACE(s->name());
    cv::Mat map;
    const cv::Mat bgr = Textured(180, 301);  // not the network's aspect ratio, odd width
    ASSERT_TRUE(s->Predict(bgr, map).ok());
    ExpectFullRangeMap(map, bgr.size());
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE(s->Predict(gray, map).ok());
    ExpectFullRangeMap(map, gray.size());
  }
  cv::Mat map;
  ASSERT_TRUE(centre.Predict(Textured(101, 201), map).ok());
  EXPECT_EQ(map.at<std::uint8_t>(50, 100), 255);  // peak at the centre
}

TEST(SaliencySources, RejectFramesThatAreNot8BitGrayOrBgr) {
  auto net = SalNavNetSaliency::Load(kLiteInt8);
  ASSERT_TRUE(net.ok()) << net.status().message();
  CenterBiasSaliency centre;
  SpectralResidualSaliency spectral;
  for (SaliencySource* s : {static_cast<SaliencySource*>(net->get()), static_cast<SaliencySource*>(&centre),
                            static_cast<SaliencySource*>(&spectral)}) {
    cv::Mat map;
    const Status f = s->Predict(cv::Mat(40, 40, CV_32FC1, cv::Scalar(1)), map);
    EXPECT_FALSE(f.ok());
    EXPECT_NE(f.message().find("CV_8UC1 or CV_8UC3"), std::string::npos) << f.message();
    EXPECT_NE(f.message().find(s->name()), std::string::npos) << f.message();
    EXPECT_FALSE(s->Predict(cv::Mat(), map).ok());
    EXPECT_FALSE(s->Predict(cv::Mat(40, 40, CV_8UC4, cv::Scalar(1)), map).ok());
  }
}

TEST(SaliencySources, ModelLoadErrorsNameTheFile) {
  auto missing = SalNavNetSaliency::Load("/nonexistent/model.safetensors");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/model.safetensors"), std::string::npos);
}

TEST(SaliencySources, ShippedModelsAreTheLiteConfiguration) {
  for (const std::string& path : {kLiteF32, kLiteInt8}) {
    auto net = SalNavNetSaliency::Load(path);
    ASSERT_TRUE(net.ok()) << net.status().message();
    EXPECT_EQ((*net)->config().height, 96);
    EXPECT_EQ((*net)->config().width, 128);
    EXPECT_FLOAT_EQ((*net)->config().width_multiplier, 0.25f);
    EXPECT_EQ((*net)->is_int8(), path == kLiteInt8);
    EXPECT_LE(kernels::cnn::NetworkMacs((*net)->config()), 2.5e9);
  }
}

TEST(SaliencySplit, ErrorsNameTheFileAndLine) {
  const fs::path dir = fs::temp_directory_path() / "attslam_split_test";
  fs::create_directories(dir);
  const fs::path csv = dir / "split.csv";
  auto write = [&](const std::string& text) {
    FILE* f = std::fopen(csv.string().c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
  };
  write("dataset,image,map,split\n");
  auto r = eval::ReadSaliencySplit(csv, dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("missing column 'fixations'"), std::string::npos) << r.status().message();
  write("dataset,image,map,fixations,split\nscene500,a.jpg,b.png,,test\n");
  r = eval::ReadSaliencySplit(csv, dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("split.csv:2"), std::string::npos) << r.status().message();
  write("dataset,image,map,fixations,split\nscene500,a.jpg,b.png,,val\n");
  r = eval::ReadSaliencySplit(csv, dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("a.jpg does not exist"), std::string::npos) << r.status().message();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace attslam::saliency
