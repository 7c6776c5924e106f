// The cv::Mat adapter of the ORB kernels: type checks with clear errors, strided views, and conversions.
#include "runtime/frontend/orb_adapter.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "runtime/frontend/orb_profile.h"

namespace attslam::frontend {
namespace {

using kernels::Isa;
using kernels::orb::OrbExtractor;
using kernels::orb::OrbFeatures;

cv::Mat Scene(int w, int h, unsigned seed) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(90));
  std::mt19937 rng(seed);
  for (int i = 0; i < 150; ++i) {
    const cv::Point p(static_cast<int>(rng() % static_cast<unsigned>(w)),
                      static_cast<int>(rng() % static_cast<unsigned>(h)));
    const cv::Size s(5 + static_cast<int>(rng() % 40), 5 + static_cast<int>(rng() % 40));
    cv::rectangle(m, cv::Rect(p, s), cv::Scalar(static_cast<double>(rng() % 256)), cv::FILLED);
  }
  return m;
}

TEST(OrbAdapter, RejectsImagesThatAreNot8BitSingleChannel) {
  const struct {
    int type;
    const char* name;
  } cases[] = {{CV_8UC3, "CV_8UC3"}, {CV_16UC1, "CV_16UC1"}, {CV_32FC1, "CV_32FC1"}, {CV_8UC4, "CV_8UC4"}};
  auto ex = std::move(OrbExtractor::Create({}, Isa::kScalar)).value();
  for (const auto& c : cases) {
    const cv::Mat m(100, 100, c.type, cv::Scalar::all(0));
    Result<kernels::orb::ImageView> v = OrbImageView(m);
    ASSERT_FALSE(v.ok()) << c.name;
    EXPECT_EQ(v.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(v.status().message().find("expected an 8-bit single-channel image (CV_8UC1)"), std::string::npos)
        << v.status().message();
    EXPECT_NE(v.status().message().find(c.name), std::string::npos) << v.status().message();
    OrbFeatures f;
    EXPECT_FALSE(ExtractOrb(*ex, m, &f).ok());
    EXPECT_EQ(f.size(), 0u);
  }
  EXPECT_FALSE(OrbImageView(cv::Mat()).ok());
  // Too small for the patch border: the kernel's message comes through.
  OrbFeatures f;
  const Status st = ExtractOrb(*ex, cv::Mat(30, 400, CV_8UC1, cv::Scalar(0)), &f);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("smaller than the patch border"), std::string::npos) << st.message();
}

TEST(OrbAdapter, StridedRoiGivesTheSameFeaturesAsACopy) {
  const cv::Mat big = Scene(800, 520, 3);
  const cv::Mat roi = big(cv::Rect(13, 7, 752, 480));
  ASSERT_FALSE(roi.isContinuous());
  auto ex = std::move(OrbExtractor::Create({}, Isa::kScalar)).value();
  OrbFeatures a, b;
  ASSERT_TRUE(ExtractOrb(*ex, roi, &a).ok());
  ASSERT_TRUE(ExtractOrb(*ex, roi.clone(), &b).ok());
  ASSERT_GT(a.size(), 100u);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.descriptors, b.descriptors);
}

TEST(OrbAdapter, ConvertsToOpenCvKeypointsAndDescriptorMat) {
  auto ex = std::move(OrbExtractor::Create({}, kernels::BestIsa())).value();
  OrbFeatures f;
  ASSERT_TRUE(ExtractOrb(*ex, Scene(640, 480, 4), &f).ok());
  std::vector<cv::KeyPoint> kps;
  ToCvKeyPoints(f, &kps);
  ASSERT_EQ(kps.size(), f.size());
  for (std::size_t i = 0; i < kps.size(); ++i) {
    EXPECT_EQ(kps[i].pt.x, f.keypoints[i].x);
    EXPECT_EQ(kps[i].pt.y, f.keypoints[i].y);
    EXPECT_EQ(kps[i].octave, f.keypoints[i].level);
    EXPECT_EQ(kps[i].angle, f.keypoints[i].angle);
    EXPECT_EQ(kps[i].response, f.keypoints[i].response);
    EXPECT_EQ(kps[i].size, f.keypoints[i].size);
  }
  const cv::Mat d = DescriptorMat(f);
  EXPECT_EQ(d.rows, static_cast<int>(f.size()));
  EXPECT_EQ(d.cols, 32);
  EXPECT_EQ(d.type(), CV_8UC1);
  EXPECT_EQ(d.ptr(5)[7], f.descriptor(5)[7]);
}

TEST(OrbProfile, LoadImageFolderReportsMissingEmptyAndCorruptInput) {
  const auto dir = std::filesystem::temp_directory_path() / ("attslam_orb_folder_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  EXPECT_EQ(LoadImageFolder(dir).status().code(), StatusCode::kNotFound);
  std::filesystem::create_directories(dir);
  EXPECT_EQ(LoadImageFolder(dir).status().code(), StatusCode::kNotFound);
  ASSERT_TRUE(cv::imwrite((dir / "a.png").string(), Scene(100, 80, 1)));
  Result<std::vector<cv::Mat>> ok = LoadImageFolder(dir);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->size(), 1u);
  {
    std::ofstream bad(dir / "b.png", std::ios::binary);
    bad << "\x89PNG\r\n\x1a\n truncated";
  }
  const Result<std::vector<cv::Mat>> broken = LoadImageFolder(dir);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("b.png"), std::string::npos) << broken.status().message();
  std::filesystem::remove_all(dir);
}

TEST(OrbProfile, ProfilesOursAndOpenCvOnTheSameFrames) {
  const std::vector<cv::Mat> frames = {Scene(400, 300, 1), Scene(400, 300, 2)};
  kernels::orb::OrbExtractorOptions o;
  o.features = 300;
  auto ex = std::move(OrbExtractor::Create(o, Isa::kScalar)).value();
  Result<OrbProfile> ours = ProfileOrb(*ex, frames, 2);
  ASSERT_TRUE(ours.ok());
  EXPECT_EQ(ours->frames, 4);
  EXPECT_GT(ours->total.median_ms, 0.0);
  EXPECT_LE(ours->total.min_ms, ours->total.median_ms);
  EXPECT_GE(ours->keypoints_min, 250);
  EXPECT_EQ(ours->keypoints_per_level.size(), 8u);
  Result<OrbProfile> theirs = ProfileOpenCvOrb(o, frames, 1);
  ASSERT_TRUE(theirs.ok());
  EXPECT_EQ(theirs->frames, 2);
  EXPECT_GT(theirs->keypoints_mean, 100.0);
  EXPECT_EQ(Summarize({3.0, 1.0, 2.0, 10.0}).median_ms, 2.5);
}

TEST(OrbProfile, ComparesOursAndOpenCvFrameByFrame) {
  const std::vector<cv::Mat> frames = {Scene(400, 300, 1), Scene(400, 300, 2), Scene(400, 300, 3)};
  kernels::orb::OrbExtractorOptions o;
  o.features = 300;
  auto ex = std::move(OrbExtractor::Create(o, Isa::kScalar)).value();
  Result<OrbComparison> c = ProfileOrbAgainstOpenCv(*ex, frames, 3);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->ours.frames, 9);
  EXPECT_EQ(c->theirs.frames, 9);
  ASSERT_EQ(c->pass_ratios.size(), 3u);
  std::vector<double> sorted = c->pass_ratios;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(c->median_pass_ratio, sorted[1]);
  EXPECT_GT(c->median_pass_ratio, 0.0);
  EXPECT_GE(c->ours.keypoints_min, 250);
  EXPECT_GT(c->theirs.keypoints_mean, 100.0);
}

}  // namespace
}  // namespace attslam::frontend
