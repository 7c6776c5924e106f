#include "runtime/io/image.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/io/io_test_util.h"
#include "tests/support/test_data.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

constexpr const char* kFrame = "euroc/V1_01_micro/mav0/cam0/data/1403715273262142976.png";

TEST(LoadGrayImage, RealFrameAndSizeCheck) {
  ATTSLAM_REQUIRE_SHARED_DATA(frame, kFrame);
  const Result<cv::Mat> image = LoadGrayImage(frame, {752, 480});
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->type(), CV_8UC1);
  EXPECT_EQ(cv::norm(*image, cv::imread(frame.string(), cv::IMREAD_GRAYSCALE), cv::NORM_INF), 0.0);

  const Result<cv::Mat> wrong = LoadGrayImage(frame, {640, 480}, "sensor.yaml resolution");
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.status().message(),
            frame.string() + ": image is 752x480 pixels, expected 640x480 from sensor.yaml resolution");
  const Result<ImageSize> size = ReadImageSize(frame);
  ASSERT_TRUE(size.ok());
  EXPECT_EQ(*size, (ImageSize{752, 480}));
}

TEST(LoadGrayImage, TruncatedPngIsRejected) {
  ATTSLAM_REQUIRE_SHARED_DATA(frame, kFrame);
  TempDir tmp;
  const std::string bytes = ReadText(frame);
  ASSERT_GT(bytes.size(), 1000u);
  for (const std::size_t keep : {bytes.size() / 2, bytes.size() - 1, bytes.size() - 12, std::size_t{40}}) {
    const fs::path cut = tmp / ("cut_" + std::to_string(keep) + ".png");
    WriteText(cut, std::string_view(bytes).substr(0, keep));
    const Result<cv::Mat> image = LoadGrayImage(cut, {752, 480});
    ASSERT_FALSE(image.ok()) << "kept " << keep << " of " << bytes.size() << " bytes";
    EXPECT_EQ(image.status().code(), StatusCode::kParseError);
    EXPECT_THAT(image.status().message(), HasSubstr(cut.string() + ": truncated PNG"));
  }
}

TEST(LoadGrayImage, CorruptPngIsRejected) {
  TempDir tmp;
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", testing::TestImage(40, 30, 1), png));
  ASSERT_TRUE(VerifyPng(png, "ok.png").ok());

  std::vector<std::uint8_t> flipped = png;
  flipped[png.size() / 2] ^= 0x40;  // inside IDAT: its CRC no longer matches
  EXPECT_THAT(VerifyPng(flipped, "f.png").message(), HasSubstr("f.png: corrupt PNG: CRC mismatch in chunk 'IDAT'"));

  std::vector<std::uint8_t> trailing = png;
  trailing.push_back(0);
  EXPECT_THAT(VerifyPng(trailing, "t.png").message(), HasSubstr("1 bytes after the IEND chunk"));

  const fs::path empty = tmp / "empty.png";
  WriteText(empty, "");
  EXPECT_THAT(LoadGrayImage(empty).status().message(), HasSubstr("empty image file"));
  const fs::path text = tmp / "text.png";
  WriteText(text, "not an image at all");
  EXPECT_THAT(LoadGrayImage(text).status().message(), HasSubstr(text.string() + ": cannot decode image"));
  EXPECT_EQ(LoadGrayImage(tmp / "absent.png").status().code(), StatusCode::kNotFound);
}

TEST(LoadGrayImage, JpegAndColourInput) {
  TempDir tmp;
  cv::Mat colour(30, 40, CV_8UC3, cv::Scalar(10, 120, 200));
  std::vector<std::uint8_t> jpg;
  ASSERT_TRUE(cv::imencode(".jpg", colour, jpg));
  const fs::path path = tmp / "c.jpg";
  WriteText(path, std::string_view(reinterpret_cast<const char*>(jpg.data()), jpg.size()));
  const Result<cv::Mat> image = LoadGrayImage(path, {40, 30});
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->type(), CV_8UC1);
  // Grey = 0.299 R + 0.587 G + 0.114 B = 0.299*200 + 0.587*120 + 0.114*10 = 131.08 (JPEG adds a little error).
  EXPECT_NEAR(cv::mean(*image)[0], 131.08, 2.0);

  const fs::path cut = tmp / "cut.jpg";
  WriteText(cut, std::string_view(reinterpret_cast<const char*>(jpg.data()), jpg.size() - 50));
  EXPECT_THAT(LoadGrayImage(cut).status().message(), HasSubstr(cut.string() + ": truncated JPEG"));
}

TEST(WritePng, WritesAtomicallyAndRoundTrips) {
  TempDir tmp;
  const cv::Mat image = testing::TestImage(33, 17, 4);
  const fs::path path = tmp / "a.png";
  ASSERT_TRUE(WritePng(path, image).ok());
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator()), 1);  // no temp file left
  const Result<cv::Mat> back = LoadGrayImage(path, {33, 17});
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(cv::norm(*back, image, cv::NORM_INF), 0.0);
  EXPECT_FALSE(WritePng(path, cv::Mat()).ok());
}

}  // namespace
}  // namespace attslam::io
