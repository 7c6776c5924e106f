// TrackingStateMachine without images: the searches of each state, tracked and lost frames, recovery, the
// lost-frame count and both halves of the reset rule at their boundaries.
#include "runtime/tracking/tracking_state.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace attslam::tracking {
namespace {

std::vector<PoseSearch> Searches(const TrackingStateMachine& m, bool motion_model_valid) {
  const std::span<const PoseSearch> s = m.Searches(motion_model_valid);
  return {s.begin(), s.end()};
}

constexpr int kBigMap = 50;  // keyframes: more than 5, so only the lost-frame count can reset

TEST(TrackingStateMachine, StartsNotInitialisedOnMapZeroWithNothingToSearch) {
  const TrackingStateMachine m(40);
  EXPECT_EQ(m.state(), TrackingState::kNotInitialized);
  EXPECT_EQ(m.map_id(), 0);
  EXPECT_EQ(m.resets(), 0);
  EXPECT_EQ(m.lost_frames(), 0);
  EXPECT_EQ(m.last_recovery_frame(), TrackingStateMachine::kNoRecovery);
  EXPECT_TRUE(Searches(m, true).empty());
  EXPECT_TRUE(Searches(m, false).empty());
}

TEST(TrackingStateMachine, SearchesPerState) {
  TrackingStateMachine m(40);
  m.OnInitialized();
  EXPECT_EQ(m.state(), TrackingState::kOk);
  EXPECT_EQ(Searches(m, true), (std::vector{PoseSearch::kMotionModel, PoseSearch::kReferenceKeyFrame}));
  EXPECT_EQ(Searches(m, false), (std::vector{PoseSearch::kReferenceKeyFrame}));
  EXPECT_FALSE(m.OnLost(kBigMap));
  EXPECT_EQ(m.state(), TrackingState::kLost);
  EXPECT_EQ(Searches(m, true), (std::vector{PoseSearch::kRecovery}));
  EXPECT_EQ(Searches(m, false), (std::vector{PoseSearch::kRecovery}));
}

TEST(TrackingStateMachine, NamesOfStatesAndSearches) {
  EXPECT_EQ(TrackingStateName(TrackingState::kNotInitialized), "not_initialized");
  EXPECT_EQ(TrackingStateName(TrackingState::kOk), "ok");
  EXPECT_EQ(TrackingStateName(TrackingState::kLost), "lost");
  EXPECT_EQ(std::string(PoseSearchName(PoseSearch::kMotionModel)), "motion");
  EXPECT_EQ(std::string(PoseSearchName(PoseSearch::kReferenceKeyFrame)), "reference");
  EXPECT_EQ(std::string(PoseSearchName(PoseSearch::kRecovery)), "recovery");
}

TEST(TrackingStateMachine, TrackedWhileOkIsNoRecovery) {
  TrackingStateMachine m(40);
  m.OnInitialized();
  EXPECT_FALSE(m.OnTracked(7));
  EXPECT_EQ(m.state(), TrackingState::kOk);
  EXPECT_EQ(m.last_recovery_frame(), TrackingStateMachine::kNoRecovery);
}

TEST(TrackingStateMachine, ARecoveryIsRememberedAndClearsTheLostCount) {
  TrackingStateMachine m(40);
  m.OnInitialized();
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(m.OnLost(kBigMap));
  EXPECT_EQ(m.lost_frames(), 3);
  EXPECT_TRUE(m.OnTracked(123));
  EXPECT_EQ(m.state(), TrackingState::kOk);
  EXPECT_EQ(m.last_recovery_frame(), 123);
  EXPECT_EQ(m.lost_frames(), 0);
  EXPECT_FALSE(m.OnTracked(124));  // ok again: not a second recovery
  EXPECT_EQ(m.last_recovery_frame(), 123);
}

TEST(TrackingStateMachine, ResetAfterExactlyTheConfiguredLostFrames) {
  TrackingStateMachine m(4);
  m.OnInitialized();
  EXPECT_FALSE(m.OnLost(kBigMap));  // 1
  EXPECT_FALSE(m.OnLost(kBigMap));  // 2
  EXPECT_FALSE(m.OnLost(kBigMap));  // 3
  EXPECT_TRUE(m.OnLost(kBigMap));   // 4 = lost_frames_before_reset
  EXPECT_EQ(m.lost_frames(), 4);
  m.OnReset();
  EXPECT_EQ(m.state(), TrackingState::kNotInitialized);
  EXPECT_EQ(m.map_id(), 1);
  EXPECT_EQ(m.resets(), 1);
  EXPECT_EQ(m.lost_frames(), 0);
}

TEST(TrackingStateMachine, LostFramesCountFromTheLastTrackedFrame) {
  // Lost 3, tracked once, lost again: the count starts over, so 4 more lost frames are needed.
  TrackingStateMachine m(4);
  m.OnInitialized();
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(m.OnLost(kBigMap));
  m.OnTracked(10);
  EXPECT_FALSE(m.OnLost(kBigMap));
  EXPECT_EQ(m.lost_frames(), 1);
  EXPECT_FALSE(m.OnLost(kBigMap));
  EXPECT_FALSE(m.OnLost(kBigMap));
  EXPECT_TRUE(m.OnLost(kBigMap));
}

TEST(TrackingStateMachine, AYoungMapIsGivenUpAtTheFirstLostFrame) {
  for (int keyframes = 0; keyframes <= 7; ++keyframes) {
    TrackingStateMachine m(40);
    m.OnInitialized();
    EXPECT_EQ(m.OnLost(keyframes), keyframes <= TrackingStateMachine::kYoungMapKeyFrames) << keyframes;
  }
  EXPECT_EQ(TrackingStateMachine::kYoungMapKeyFrames, 5);
}

TEST(TrackingStateMachine, ResetsCountUpAndEachStartsANewMap) {
  TrackingStateMachine m(1);
  for (int r = 1; r <= 3; ++r) {
    m.OnInitialized();
    EXPECT_TRUE(m.OnLost(kBigMap));  // one lost frame is enough with lost_frames_before_reset = 1
    m.OnReset();
    EXPECT_EQ(m.map_id(), r);
    EXPECT_EQ(m.resets(), r);
    EXPECT_EQ(m.state(), TrackingState::kNotInitialized);
  }
}

TEST(TrackingStateMachine, TheRecoveryFrameSurvivesAReset) {
  // "After a recovery" rules (keyframe decision, local-map thresholds) keep counting from the last recovery.
  TrackingStateMachine m(2);
  m.OnInitialized();
  m.OnLost(kBigMap);
  m.OnTracked(50);
  m.OnLost(kBigMap);
  EXPECT_TRUE(m.OnLost(kBigMap));
  m.OnReset();
  EXPECT_EQ(m.last_recovery_frame(), 50);
}

}  // namespace
}  // namespace attslam::tracking
