#include "runtime/saliency/map_directory.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "runtime/saliency/source_spec.h"

namespace attslam::saliency {
namespace {

namespace fs = std::filesystem;

class MapDirectoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("attslam_maps_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(std::int64_t stamp, const cv::Mat& image) {
    ASSERT_TRUE(cv::imwrite((dir_ / (std::to_string(stamp) + ".png")).string(), image));
  }
  fs::path dir_;
  const cv::Mat frame_ = cv::Mat(6, 8, CV_8UC1, cv::Scalar(0));
};

TEST_F(MapDirectoryTest, ReadsTheMapNamedByTheFrameTimestamp) {
  cv::Mat m(6, 8, CV_8UC1, cv::Scalar(7));
  m.at<std::uint8_t>(2, 3) = 200;
  Write(1403715273262142976, m);
  auto source = MapDirectorySaliency::Open(dir_);
  ASSERT_TRUE(source.ok()) << source.status().message();
  cv::Mat out;
  ASSERT_TRUE((*source)->PredictAt(frame_, 1403715273262142976, out).ok());
  ASSERT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(out.at<std::uint8_t>(2, 3), 200);
  EXPECT_EQ(out.at<std::uint8_t>(0, 0), 7);
  // Without a timestamp there is nothing to look up.
  EXPECT_FALSE((*source)->Predict(frame_, out).ok());
}

TEST_F(MapDirectoryTest, MissingTruncatedColourAndWrongSizeMapsNameTheFrameAndFile) {
  auto source = MapDirectorySaliency::Open(dir_);
  ASSERT_TRUE(source.ok());
  cv::Mat out;
  Status s = (*source)->PredictAt(frame_, 1000, out);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("frame 1000"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("1000.png"), std::string::npos) << s.message();

  // A truncated PNG: the first 40 bytes of a valid one.
  Write(2000, cv::Mat(6, 8, CV_8UC1, cv::Scalar(9)));
  const fs::path p = dir_ / "2000.png";
  std::vector<char> bytes(40);
  std::ifstream(p, std::ios::binary).read(bytes.data(), 40);
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), 40);
  s = (*source)->PredictAt(frame_, 2000, out);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("2000.png"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("cannot be decoded"), std::string::npos) << s.message();

  Write(3000, cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  s = (*source)->PredictAt(frame_, 3000, out);
  EXPECT_NE(s.message().find("8-bit grey"), std::string::npos) << s.message();

  Write(4000, cv::Mat(5, 8, CV_8UC1, cv::Scalar(1)));
  s = (*source)->PredictAt(frame_, 4000, out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("is 8x5, expected the frame's 8x6"), std::string::npos) << s.message();
}

TEST_F(MapDirectoryTest, OpenRejectsAFolderThatDoesNotExist) {
  auto source = MapDirectorySaliency::Open(dir_ / "nope");
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.status().message().find("nope"), std::string::npos);
}

TEST(SaliencySpec, ParsesEveryNameAndRejectsOthersListingTheChoices) {
  EXPECT_EQ(SaliencySpec::Parse("none")->kind, SaliencyKind::kNone);
  EXPECT_EQ(SaliencySpec::Parse("salnavnet")->kind, SaliencyKind::kSalNavNet);
  EXPECT_EQ(SaliencySpec::Parse("salnavnet-f32")->kind, SaliencyKind::kSalNavNetF32);
  EXPECT_EQ(SaliencySpec::Parse("centre")->kind, SaliencyKind::kCentre);
  EXPECT_EQ(SaliencySpec::Parse("spectral")->kind, SaliencyKind::kSpectral);
  auto maps = SaliencySpec::Parse("maps:/data/salient/V1_01");
  ASSERT_TRUE(maps.ok());
  EXPECT_EQ(maps->kind, SaliencyKind::kMaps);
  EXPECT_EQ(maps->maps_dir, fs::path("/data/salient/V1_01"));
  EXPECT_EQ(maps->ToString(), "maps:/data/salient/V1_01");
  for (const char* bad : {"", "salience", "maps:", "SalNavNet"}) {
    auto r = SaliencySpec::Parse(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("expected none, salnavnet"), std::string::npos) << r.status().message();
  }
}

TEST(SaliencySpec, MakesNoSourceForTheBaselineAndNamesAMissingModelFile) {
  auto none = MakeSaliencySource(*SaliencySpec::Parse("none"), "/nowhere");
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(*none, nullptr);
  auto centre = MakeSaliencySource(*SaliencySpec::Parse("centre"), "/nowhere");
  ASSERT_TRUE(centre.ok());
  ASSERT_NE(*centre, nullptr);
  auto net = MakeSaliencySource(*SaliencySpec::Parse("salnavnet"), "/nowhere");
  ASSERT_FALSE(net.ok());
  EXPECT_NE(net.status().message().find("/nowhere/salnavnet_lite_int8.safetensors"), std::string::npos)
      << net.status().message();
}

TEST(SaliencySpec, LoadsTheShippedLiteModels) {
  const fs::path models = fs::path(ATTSLAM_SOURCE_DIR) / "quantized_models" / "salnavnet";
  for (const char* name : {"salnavnet", "salnavnet-f32"}) {
    auto net = MakeSaliencySource(*SaliencySpec::Parse(name), models);
    ASSERT_TRUE(net.ok()) << net.status().message();
    cv::Mat map;
    ASSERT_TRUE((*net)->PredictAt(cv::Mat(96, 128, CV_8UC1, cv::Scalar(90)), 0, map).ok());
    EXPECT_EQ(map.size(), cv::Size(128, 96));
  }
}

}  // namespace
}  // namespace attslam::saliency
