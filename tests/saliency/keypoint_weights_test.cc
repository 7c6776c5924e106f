#include "runtime/saliency/keypoint_weights.h"

#include <gtest/gtest.h>

#include <vector>

namespace attslam::saliency {
namespace {

kernels::orb::Keypoint At(float x, float y) {
  kernels::orb::Keypoint k;
  k.x = x;
  k.y = y;
  return k;
}

TEST(KeypointWeights, PaperFormulaAtTheContainingPixel) {
  // 4 x 3 map, value = 10 * x + 100 * y: the pixel a keypoint falls in is readable from the weight.
  cv::Mat map(3, 4, CV_8UC1);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) map.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(10 * x + 100 * y);
  }
  const std::vector<kernels::orb::Keypoint> keypoints = {
      At(0.0f, 0.0f),   // pixel (0, 0): p = 0
      At(1.4f, 0.6f),   // rounds to (1, 1): p = 110
      At(2.5f, 1.49f),  // lround(2.5) = 3 (half away from zero), (3, 1): p = 130
      At(3.6f, 2.7f),   // past the last pixel centre: clamped to (3, 2), p = 230
      At(-0.4f, -0.2f)  // just left of the first centre: (0, 0)
  };
  std::vector<float> w;
  ASSERT_TRUE(KeypointWeights(map, keypoints, {.floor = 25.0}, &w).ok());
  ASSERT_EQ(w.size(), 5u);
  EXPECT_FLOAT_EQ(w[0], 25.0f / 255.0f);
  EXPECT_FLOAT_EQ(w[1], 135.0f / 255.0f);
  EXPECT_FLOAT_EQ(w[2], 155.0f / 255.0f);
  EXPECT_FLOAT_EQ(w[3], 255.0f / 255.0f);
  EXPECT_FLOAT_EQ(w[4], 25.0f / 255.0f);
}

TEST(KeypointWeights, FloorZeroLetsAZeroSaliencyKeypointVanishAndFullSaliencyWeighsOne) {
  cv::Mat map(2, 2, CV_8UC1, cv::Scalar(0));
  map.at<std::uint8_t>(1, 1) = 255;
  std::vector<float> w;
  ASSERT_TRUE(KeypointWeights(map, std::vector{At(0, 0), At(1, 1)}, {.floor = 0.0}, &w).ok());
  EXPECT_EQ(w[0], 0.0f);
  EXPECT_EQ(w[1], 1.0f);
}

TEST(KeypointWeights, ReusesTheOutputAndAcceptsNoKeypoints) {
  const cv::Mat map(2, 2, CV_8UC1, cv::Scalar(51));
  std::vector<float> w(100, -1.0f);
  w.reserve(128);
  const float* storage = w.data();
  ASSERT_TRUE(KeypointWeights(map, std::vector{At(1, 1)}, {.floor = 0.0}, &w).ok());
  EXPECT_EQ(w.size(), 1u);
  EXPECT_EQ(w.data(), storage);
  EXPECT_FLOAT_EQ(w[0], 0.2f);
  ASSERT_TRUE(KeypointWeights(map, {}, {.floor = 0.0}, &w).ok());
  EXPECT_TRUE(w.empty());
}

TEST(KeypointWeights, RejectsABadMapOrFloorNamingIt) {
  std::vector<float> w;
  const std::vector<kernels::orb::Keypoint> one = {At(0, 0)};
  Status s = KeypointWeights(cv::Mat(), one, {}, &w);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("CV_8UC1"), std::string::npos) << s.message();
  s = KeypointWeights(cv::Mat(2, 2, CV_32FC1, cv::Scalar(0.5)), one, {}, &w);
  EXPECT_FALSE(s.ok());
  s = KeypointWeights(cv::Mat(2, 2, CV_8UC1, cv::Scalar(0)), one, {.floor = -1.0}, &w);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("Saliency.floor"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace attslam::saliency
