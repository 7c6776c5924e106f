// The tracking state machine of a monocular camera (ORB-SLAM2's Tracking::mState), without images: which pose
// searches a frame tries, what a tracked or a lost frame does to the state, and when the map is given up.
//
//   not initialised --(two-view initialisation succeeds)--> ok
//   ok   --(tracked)--> ok            lost --(tracked)--> ok, a recovery: the frame index is remembered
//   ok   --(not tracked)--> lost      lost --(not tracked)--> lost, one more lost frame
//   lost --(reset rule)--> not initialised, on a new map (map_id + 1)
// Reset rule: lost for lost_frames_before_reset frames in a row, or lost in a map of at most 5 keyframes
// (ORB-SLAM2 resets a map that young at once: too little of it to relocalise against).
//
// Searches per frame, tried in order until one gives a pose (then the local map refines it):
//   ok with a motion model  the last frame through the motion model, then the reference keyframe
//   ok without one          the reference keyframe
//   lost                    recovery: the reference keyframe with a wider window (ORB-SLAM's relocalisation
//                           stand-in until place recognition arrives)
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace attslam::tracking {

enum class TrackingState { kNotInitialized, kOk, kLost };
std::string_view TrackingStateName(TrackingState state);

enum class PoseSearch { kMotionModel, kReferenceKeyFrame, kRecovery };
// FrameResult::method of a frame tracked by `search`: "motion", "reference", "recovery".
const char* PoseSearchName(PoseSearch search);

class TrackingStateMachine {
 public:
  // A map of at most this many keyframes is given up at the first lost frame (ORB-SLAM2: KeyFramesInMap() <= 5).
  static constexpr int kYoungMapKeyFrames = 5;
  // No recovery yet: far enough in the past that no "after a recovery" rule applies to frame 0.
  static constexpr std::int64_t kNoRecovery = -1000000;

  explicit TrackingStateMachine(int lost_frames_before_reset) : lost_frames_before_reset_(lost_frames_before_reset) {}

  TrackingState state() const { return state_; }
  int map_id() const { return map_id_; }
  int resets() const { return resets_; }
  int lost_frames() const { return lost_frames_; }
  std::int64_t last_recovery_frame() const { return last_recovery_frame_; }

  // The searches to try this frame, in order; empty while not initialised.
  std::span<const PoseSearch> Searches(bool motion_model_valid) const;

  // Not initialised -> ok.
  void OnInitialized() { state_ = TrackingState::kOk; }
  // The frame `frame_index` was tracked: -> ok. True when it came back from lost (a recovery, remembered).
  bool OnTracked(std::int64_t frame_index);
  // The frame was not tracked: -> lost, counting lost frames from the last tracked one. True when the reset rule
  // fires for a map of `map_keyframes` keyframes; the caller then resets (OnReset).
  bool OnLost(int map_keyframes);
  // Gives the map up: -> not initialised on map map_id() + 1.
  void OnReset();

 private:
  int lost_frames_before_reset_;
  TrackingState state_ = TrackingState::kNotInitialized;
  int map_id_ = 0;
  int resets_ = 0;
  int lost_frames_ = 0;
  std::int64_t last_recovery_frame_ = kNoRecovery;
};

}  // namespace attslam::tracking
