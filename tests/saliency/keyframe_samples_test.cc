// KeyframeSaliencySamples: a few keyframes kept evenly over a run of unknown length, without allocating once warm.
#include <gtest/gtest.h>

#include <vector>

#include "runtime/saliency/keyframe_samples.h"
#include "tests/support/allocation_counter.h"

namespace attslam::saliency {
namespace {

std::vector<std::int64_t> Frames(const KeyframeSaliencySamples& s) {
  std::vector<std::int64_t> frames;
  for (const KeyframeSaliencySample& k : s.Picked()) frames.push_back(k.frame_index);
  return frames;
}

TEST(KeyframeSaliencySamples, KeepsEvenlySpreadKeyframesWhateverTheRunsLength) {
  const cv::Mat image(8, 8, CV_8UC1, cv::Scalar(10)), map(8, 8, CV_8UC1, cv::Scalar(200));
  KeyframeSaliencySamples s(3);
  EXPECT_TRUE(s.Picked().empty());
  s.Offer(5, image, map);
  EXPECT_EQ(Frames(s), (std::vector<std::int64_t>{5}));
  s.Offer(5, image, map);  // a repeat is ignored
  s.Offer(9, image, map);
  EXPECT_EQ(Frames(s), (std::vector<std::int64_t>{5, 9}));
  // Keyframes at frames 0, 10, 20, ...: 100 of them. Kept: every stride-th, stride a power of two; picked: 3 of
  // them from the first to the last kept.
  KeyframeSaliencySamples run(3);
  for (int k = 0; k < 100; ++k) run.Offer(10 * k, image, map);
  EXPECT_EQ(run.offered(), 100);
  // 6 slots: stride 32 after 100 offers keeps numbers 0, 32, 64, 96 -> frames 0, 320, 640, 960; 3 picked evenly.
  EXPECT_EQ(Frames(run), (std::vector<std::int64_t>{0, 640, 960}));
  const std::vector<KeyframeSaliencySample> picked = run.Picked();
  EXPECT_EQ(picked[1].map.at<unsigned char>(3, 3), 200);
  EXPECT_EQ(picked[1].image.at<unsigned char>(3, 3), 10);
}

TEST(KeyframeSaliencySamples, OffersAllocateNothingOnceEverySlotHasHeldAFrame) {
  const cv::Mat image(48, 64, CV_8UC1, cv::Scalar(1)), map(48, 64, CV_8UC1, cv::Scalar(2));
  KeyframeSaliencySamples s(6);
  int frame = 0;
  for (; frame < 12; ++frame) s.Offer(frame, image, map);  // fills the 12 slots: their buffers are made here
  testing::AllocationCounter::Reset();
  testing::AllocationCounter::ArmThisThread(true);
  for (; frame < 5000; ++frame) s.Offer(frame, image, map);
  testing::AllocationCounter::ArmThisThread(false);
  EXPECT_EQ(testing::AllocationCounter::Count(), 0);
}

TEST(SaliencyOverlay, BlendsTheMapsColoursOverTheGreyImage) {
  const cv::Mat image(4, 4, CV_8UC1, cv::Scalar(100)), low(4, 4, CV_8UC1, cv::Scalar(0)),
      high(4, 4, CV_8UC1, cv::Scalar(255));
  const cv::Vec3b blue_ish = SaliencyOverlay(image, low).at<cv::Vec3b>(0, 0);
  const cv::Vec3b red_ish = SaliencyOverlay(image, high).at<cv::Vec3b>(0, 0);
  EXPECT_GT(blue_ish[0], blue_ish[2]);  // BGR: JET is blue where the map is low ...
  EXPECT_GT(red_ish[2], red_ish[0]);    // ... and red where it is high
  EXPECT_EQ(SaliencyOverlay(image, low, 0.0).at<cv::Vec3b>(1, 1), cv::Vec3b(100, 100, 100));
}

}  // namespace
}  // namespace attslam::saliency
