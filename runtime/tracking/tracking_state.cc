#include "runtime/tracking/tracking_state.h"

namespace attslam::tracking {

std::string_view TrackingStateName(TrackingState state) {
  switch (state) {
    case TrackingState::kNotInitialized: return "not_initialized";
    case TrackingState::kOk: return "ok";
    case TrackingState::kLost: return "lost";
  }
  return "unknown";
}

const char* PoseSearchName(PoseSearch search) {
  switch (search) {
    case PoseSearch::kMotionModel: return "motion";
    case PoseSearch::kReferenceKeyFrame: return "reference";
    case PoseSearch::kRecovery: return "recovery";
  }
  return "";
}

std::span<const PoseSearch> TrackingStateMachine::Searches(bool motion_model_valid) const {
  static constexpr PoseSearch kWithMotionModel[] = {PoseSearch::kMotionModel, PoseSearch::kReferenceKeyFrame};
  static constexpr PoseSearch kWithoutMotionModel[] = {PoseSearch::kReferenceKeyFrame};
  static constexpr PoseSearch kWhenLost[] = {PoseSearch::kRecovery};
  switch (state_) {
    case TrackingState::kNotInitialized: return {};
    case TrackingState::kOk:
      if (motion_model_valid) return kWithMotionModel;
      return kWithoutMotionModel;
    case TrackingState::kLost: return kWhenLost;
  }
  return {};
}

bool TrackingStateMachine::OnTracked(std::int64_t frame_index) {
  const bool recovered = state_ == TrackingState::kLost;
  if (recovered) last_recovery_frame_ = frame_index;
  state_ = TrackingState::kOk;
  lost_frames_ = 0;
  return recovered;
}

bool TrackingStateMachine::OnLost(int map_keyframes) {
  if (state_ == TrackingState::kOk) lost_frames_ = 0;
  state_ = TrackingState::kLost;
  ++lost_frames_;
  return lost_frames_ >= lost_frames_before_reset_ || map_keyframes <= kYoungMapKeyFrames;
}

void TrackingStateMachine::OnReset() {
  ++resets_;
  ++map_id_;
  state_ = TrackingState::kNotInitialized;
  lost_frames_ = 0;
}

}  // namespace attslam::tracking
