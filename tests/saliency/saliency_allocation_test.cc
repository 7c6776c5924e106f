// A warmed-up SalNavNet saliency source allocates nothing per frame: no operator new (counted by the replacement
// below, this test binary only) and the OpenCV buffers it writes (the output map) keep their storage.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "runtime/saliency/saliency_source.h"
#include "tests/support/allocation_counter.h"

namespace attslam::saliency {
namespace {

using Counter = attslam::testing::AllocationCounter;

TEST(SaliencyAllocation, WarmSalNavNetFramesDoNotAllocate) {
  for (const char* file : {"salnavnet_lite_int8.safetensors", "salnavnet_lite_f32.safetensors"}) {
    SCOPED_TRACE(file);
    auto net = SalNavNetSaliency::Load(std::string(ATTSLAM_SOURCE_DIR "/quantized_models/salnavnet/") + file);
    ASSERT_TRUE(net.ok()) << net.status().message();
    cv::RNG rng(11);
    cv::Mat frames[5];
    for (cv::Mat& f : frames) {
      f.create(480, 752, CV_8UC1);  // EuRoC size, gray: exercises the gray -> BGR conversion too
      rng.fill(f, cv::RNG::UNIFORM, 0, 256);
    }
    cv::Mat map;
    // Warm-up: two frames, because the encoder outputs of frames t and t-1 live in two buffers used in turn.
    ASSERT_TRUE((*net)->Predict(frames[0], map).ok());
    ASSERT_TRUE((*net)->Predict(frames[1], map).ok());
    const std::uint8_t* storage = map.data;
    for (int i = 2; i < 5; ++i) {
      Counter::Reset();
      Counter::Arm(true);
      const Status st = (*net)->Predict(frames[i], map);
      Counter::Arm(false);
      ASSERT_TRUE(st.ok());
      EXPECT_EQ(Counter::Count(), 0) << "frame " << i;
      EXPECT_EQ(map.data, storage) << "frame " << i << ": the output map was reallocated";
    }
    // The counter counts: loading a model allocates.
    Counter::Reset();
    Counter::Arm(true);
    auto again = SalNavNetSaliency::Load(std::string(ATTSLAM_SOURCE_DIR "/quantized_models/salnavnet/") + file);
    Counter::Arm(false);
    ASSERT_TRUE(again.ok());
    EXPECT_GT(Counter::Count(), 0);
  }
}

}  // namespace
}  // namespace attslam::saliency
