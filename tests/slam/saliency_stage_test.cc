// The saliency stage's schedule, driven step by step: a fake source that blocks on a gate lets the test queue a
// known batch behind a map in progress, so which frames get a map, in which order, and which weights each
// keyframe leaves with are exact. The frame's index is written in its pixels and the fake's map of frame i is the
// constant 10 i, so a keypoint weight of (10 i + b) / 255 proves the keyframe was weighted from frame i's own map.
#include "runtime/slam/saliency_stage.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <variant>
#include <vector>

// The replacement operator new/delete pair malloc with free, which GCC cannot see through.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/allocation_counter.h"

namespace attslam::slam {
namespace {

struct Shared {
  std::atomic<bool> gate_open{true};
  std::atomic<int> entered{0};
  std::atomic<int> busy_polls{0};
  std::atomic<bool> mapping_busy{false};
  std::atomic<int> forwarded{0};
  std::vector<int> computed;                   // stage thread; read after Stop
  std::vector<map::MappingMessage> messages;   // stage thread; read after Stop
};

class GatedSource final : public saliency::SaliencySource {
 public:
  explicit GatedSource(Shared* shared) : shared_(shared) {}
  Status Predict(const cv::Mat& frame, cv::Mat& map) override {
    const int index = frame.at<std::uint8_t>(0, 0);
    shared_->computed.push_back(index);
    shared_->entered.fetch_add(1, std::memory_order_release);
    while (!shared_->gate_open.load(std::memory_order_acquire)) std::this_thread::yield();
    map.create(frame.size(), CV_8UC1);
    map.setTo(10 * index);
    return Status::Ok();
  }
  std::string name() const override { return "gated"; }

 private:
  Shared* shared_;
};

SaliencyFrame Frame(int index) {
  return SaliencyFrame(index, 1000 + index, cv::Mat(16, 16, CV_8UC1, cv::Scalar(index)));
}

std::shared_ptr<const map::KeyFrameData> KeyFrame(int frame_index) {
  auto kf = std::make_shared<map::KeyFrameData>();
  kf->frame_index = frame_index;
  kf->features.keypoints.resize(2);
  kf->features.keypoints[0].x = 1.0f;
  kf->features.keypoints[1].x = 14.2f;
  kf->features.keypoints[1].y = 9.6f;
  kf->weights = {1.0f, 1.0f};  // tracking's (here: the baseline's) weights, to be replaced
  return kf;
}

void WaitFor(const std::atomic<int>& counter, int value) {
  while (counter.load(std::memory_order_acquire) < value) std::this_thread::yield();
}

constexpr double kFloor = 16.0;
float Weight(int frame_index) { return static_cast<float>((10.0 * frame_index + kFloor) / 255.0); }

TEST(SaliencyStage, ComputesEveryKeyframesOwnMapAndOnlyTheNewestOtherFrameInOrder) {
  Shared shared;
  saliency::WeightOptions weights;
  weights.floor = kFloor;
  SaliencyStage stage(
      std::make_unique<GatedSource>(&shared), weights, 64,
      [&](map::MappingMessage&& m) {
        shared.messages.push_back(std::move(m));
        shared.forwarded.fetch_add(1, std::memory_order_release);
      },
      [&] {
        shared.busy_polls.fetch_add(1, std::memory_order_release);
        return shared.mapping_busy.load(std::memory_order_acquire);
      });
  ASSERT_TRUE(stage.Start(std::nullopt).ok());

  // 1. Frame 0 is in progress while 1..5 and keyframe 3's message queue up behind it.
  shared.gate_open = false;
  stage.PostFrame(Frame(0));
  WaitFor(shared.entered, 1);
  for (int i = 1; i <= 3; ++i) stage.PostFrame(Frame(i));
  map::NewKeyFrameMessage kf3;
  kf3.data = KeyFrame(3);
  stage.Send(kf3, Frame(3));
  stage.PostFrame(Frame(4));
  stage.PostFrame(Frame(5));
  shared.gate_open = true;
  WaitFor(shared.entered, 3);  // 3 (its message follows) and 5 (the newest); 1, 2 and 4 are superseded
  while (true) {
    const PublishedSaliencyMap* newest = stage.TakeLatest();
    if (newest != nullptr && newest->frame_index == 5) {
      EXPECT_EQ(newest->map.at<std::uint8_t>(3, 3), 50);
      break;
    }
    std::this_thread::yield();
  }

  // 2. Frame 6 becomes the initialisation reference (held); frame 8 completes the map with 6 as keyframe 1.
  shared.gate_open = false;
  stage.PostFrame(Frame(6));
  WaitFor(shared.entered, 4);
  stage.Hold(Frame(6));
  stage.PostFrame(Frame(7));
  stage.PostFrame(Frame(8));
  map::InitialMapMessage init;
  init.kf1 = KeyFrame(6);
  init.kf2 = KeyFrame(8);
  stage.Send(init, Frame(8));
  shared.gate_open = true;
  WaitFor(shared.forwarded, 2);

  // 3. Mapping busy: a frame only tracking wants is deferred, but a keyframe's own map is computed regardless.
  shared.gate_open = false;
  stage.PostFrame(Frame(9));
  WaitFor(shared.entered, 6);
  const int polls = shared.busy_polls.load();
  shared.mapping_busy = true;
  stage.PostFrame(Frame(10));
  stage.PostFrame(Frame(11));
  shared.gate_open = true;
  WaitFor(shared.busy_polls, polls + 1);  // frame 11, the newest, met a busy mapping
  map::NewKeyFrameMessage kf11;
  kf11.data = KeyFrame(11);
  stage.Send(kf11, Frame(11));
  WaitFor(shared.forwarded, 3);
  stage.Stop();

  EXPECT_EQ(shared.computed, (std::vector<int>{0, 3, 5, 6, 8, 9, 11}));
  ASSERT_EQ(shared.messages.size(), 3u);
  const auto& m3 = std::get<map::NewKeyFrameMessage>(shared.messages[0]);
  EXPECT_EQ(m3.data->weights, (std::vector<float>{Weight(3), Weight(3)}));
  const auto& m_init = std::get<map::InitialMapMessage>(shared.messages[1]);
  EXPECT_EQ(m_init.kf1->weights, (std::vector<float>{Weight(6), Weight(6)}));  // the held reference's own map
  EXPECT_EQ(m_init.kf2->weights, (std::vector<float>{Weight(8), Weight(8)}));
  EXPECT_EQ(std::get<map::NewKeyFrameMessage>(shared.messages[2]).data->weights,
            (std::vector<float>{Weight(11), Weight(11)}));
  // The keyframe data tracking sent is immutable: the stage weighted copies.
  EXPECT_EQ(kf3.data->weights, (std::vector<float>{1.0f, 1.0f}));

  const SaliencyStageStats& st = stage.stats();
  EXPECT_EQ(st.maps, 7);
  EXPECT_EQ(st.frames_skipped, 5);   // 1, 2, 4, 7, 10
  EXPECT_EQ(st.frames_deferred, 1);  // 11, before its keyframe message came
  EXPECT_EQ(st.frames_dropped, 0);
  EXPECT_EQ(st.keyframes_own_map, 4);
  EXPECT_EQ(st.keyframes_other_map, 0);
  EXPECT_EQ(st.map_ms.size(), 7u);
}

class FailingSource final : public saliency::SaliencySource {
 public:
  Status Predict(const cv::Mat& frame, cv::Mat& map) override {
    if (frame.at<std::uint8_t>(0, 0) >= 2) return Status::NotFound("no map file /maps/2.png");
    map = cv::Mat(frame.size(), CV_8UC1, cv::Scalar(0));
    return Status::Ok();
  }
  std::string name() const override { return "failing"; }
};

TEST(SaliencyStage, AFailedMapIsReportedWithItsFrameAndMessagesStillReachMapping) {
  std::atomic<int> forwarded{0};
  SaliencyStage stage(
      std::make_unique<FailingSource>(), saliency::WeightOptions{}, 64,
      [&](map::MappingMessage&&) { forwarded.fetch_add(1, std::memory_order_release); }, [] { return false; });
  ASSERT_TRUE(stage.Start(std::nullopt).ok());
  EXPECT_FALSE(stage.failure().has_value());
  stage.PostFrame(Frame(1));
  map::NewKeyFrameMessage kf;
  kf.data = KeyFrame(2);
  stage.Send(kf, Frame(2));
  WaitFor(forwarded, 1);
  const std::optional<Status> failure = stage.failure();
  ASSERT_TRUE(failure.has_value());
  EXPECT_NE(failure->message().find("frame 2"), std::string::npos) << failure->message();
  EXPECT_NE(failure->message().find("/maps/2.png"), std::string::npos) << failure->message();
  stage.Stop();
  EXPECT_EQ(stage.stats().keyframes_other_map, 1);
}

// What tracking does per frame with the stage (post the frame, take the newest map) allocates nothing on the
// tracking thread: the request moves into a preallocated ring slot and the image is shared, not copied.
TEST(SaliencyStage, PostingAndTakingAllocateNothingOnTheTrackingThread) {
  Shared shared;
  SaliencyStage stage(
      std::make_unique<GatedSource>(&shared), saliency::WeightOptions{}, 64, [&](map::MappingMessage&&) {},
      [] { return false; });
  ASSERT_TRUE(stage.Start(std::nullopt).ok());
  std::vector<SaliencyFrame> frames;
  for (int i = 0; i < 40; ++i) frames.push_back(Frame(i));
  long allocations = 0;
  for (int i = 0; i < 40; ++i) {
    using Counter = attslam::testing::AllocationCounter;
    Counter::Reset();
    Counter::ArmThisThread(true);
    stage.PostFrame(frames[static_cast<std::size_t>(i)]);
    const PublishedSaliencyMap* newest = stage.TakeLatest();
    Counter::ArmThisThread(false);
    allocations += Counter::Count();
    if (newest != nullptr) {
      EXPECT_LE(newest->frame_index, i);
    }
  }
  // The newest frame, 39, is computed (mapping is idle); the stage did work while tracking posted.
  for (const PublishedSaliencyMap* m = stage.TakeLatest(); m == nullptr || m->frame_index != 39;
       m = stage.TakeLatest()) {
    std::this_thread::yield();
  }
  stage.Stop();
  EXPECT_EQ(allocations, 0);
  EXPECT_GE(stage.stats().maps, 1);
}

}  // namespace
}  // namespace attslam::slam
