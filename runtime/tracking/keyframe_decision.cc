#include "runtime/tracking/keyframe_decision.h"

#include <string>

#include "kernels/common/format.h"

namespace attslam::tracking {

Status KeyFrameDecisionOptions::Validate() const {
  if (min_frames < 0)
    return Status::InvalidArgument("keyframes.min_frames: expected >= 0, got " + std::to_string(min_frames));
  if (max_frames < 1 || max_frames < min_frames) {
    return Status::InvalidArgument("keyframes.max_frames: expected >= max(1, min_frames), got " +
                                   std::to_string(max_frames));
  }
  if (!(ref_ratio > 0 && ref_ratio <= 1)) {
    return Status::InvalidArgument("keyframes.ref_ratio: expected in (0, 1], got " + std::to_string(ref_ratio));
  }
  if (!(still_baseline_ratio >= 0 && still_baseline_ratio < 1)) {
    return Status::InvalidArgument("keyframes.still_baseline_ratio: expected in [0, 1) (0: off), got " +
                                   MessageNumber(still_baseline_ratio));
  }
  if (!(still_max_rotation_deg >= 0)) {
    return Status::InvalidArgument("keyframes.still_max_rotation_deg: expected >= 0, got " +
                                   MessageNumber(still_max_rotation_deg));
  }
  if (still_min_inliers < 0) {
    return Status::InvalidArgument("keyframes.still_min_inliers: expected >= 0, got " +
                                   std::to_string(still_min_inliers));
  }
  if (min_inliers < 0) {
    return Status::InvalidArgument("keyframes.min_inliers: expected >= 0, got " + std::to_string(min_inliers));
  }
  return Status::Ok();
}

KeyFrameVerdict KeyFrameDecision::Decide(const KeyFrameInputs& in) const {
  if (InRecoveryWindow(in)) return KeyFrameVerdict::kNo;
  const int ref_points = in.map_keyframes <= 2 ? in.reference_points_2 : in.reference_points_3;
  const std::int64_t since = in.frame_index - in.last_keyframe_frame;
  const bool c1a = since >= options_.max_frames;
  const bool c1b = since >= options_.min_frames && in.mapping_idle;
  const bool c2 = in.inliers < options_.ref_ratio * ref_points && in.inliers > options_.min_inliers;
  if (!((c1a || c1b) && c2)) return KeyFrameVerdict::kNo;
  if (StandingStill(in)) return KeyFrameVerdict::kStandingStill;
  return in.mapping_idle ? KeyFrameVerdict::kInsert : KeyFrameVerdict::kWantedButMappingBusy;
}

}  // namespace attslam::tracking
