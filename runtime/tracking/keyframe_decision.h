// When a frame becomes a keyframe: ORB-SLAM's monocular rules (Tracking::NeedNewKeyFrame), and the seam for the
// entropy-ratio criterion of Attention-SLAM.
//
//   c1a  at least max_frames frames since the last keyframe
//   c1b  at least min_frames frames since the last keyframe and mapping idle
//   c2   tracked inliers < ref_ratio * (points of the reference keyframe seen by >= n_min keyframes), n_min = 2
//        while the map has at most 2 keyframes, else 3; and more than min_inliers inliers
//   insert when (c1a or c1b) and c2, and mapping accepts keyframes; when it does not, a monocular system asks local
//   BA to stop and inserts nothing this frame. No keyframe in the first max_frames frames after a recovery while
//   the map holds more than max_frames keyframes.
// Not in ORB-SLAM: no keyframe while the camera stands still. A frame that has neither moved (camera centre within
// still_baseline_ratio of the median depth of its matched points from the last keyframe's: the baseline below
// which triangulation refuses a keyframe pair) nor turned (< still_max_rotation_deg) adds no geometry. Over a
// repeated texture it does harm: seen again from the same place, points triangulated from a twin match (a wrong
// depth) are confirmed and pass culling, and at the next take-off they pull the pose towards no motion, which
// shrinks the map's scale (measured on the shared renderer's MH_01 seed 2, one thread: 0.70 m ATE and an 8.4x
// scale jump without this rule, 0.011 m and 1.016x with it and the triangulation ratio test). While tracking holds fewer than still_min_inliers inliers the rule stands
// aside (a fresh keyframe then helps the local map more than it risks).
// Attention-SLAM's entropy criterion (entropy_criterion.h) acts on Decide()'s verdict: it may veto it, or add a
// keyframe where MayInsert() holds.
#pragma once

#include <cstdint>
#include <optional>

#include "kernels/common/status.h"

namespace attslam::tracking {

struct KeyFrameDecisionOptions {
  int min_frames = 0;    // ORB-SLAM: 0
  int max_frames = 20;   // ORB-SLAM: the frame rate
  double ref_ratio = 0.9;  // monocular
  int min_inliers = 15;
  double still_baseline_ratio = 0.01;  // 0: off (ORB-SLAM)
  double still_max_rotation_deg = 5.0;
  int still_min_inliers = 50;
  Status Validate() const;
};

// How far a frame is from the last keyframe (KeyFrameInputs::motion).
struct MotionSinceKeyFrame {
  double baseline_depth_ratio = 0;  // |c_frame - c_keyframe| / median depth of the frame's matched points
  double rotation_deg = 0;
};

struct KeyFrameInputs {
  std::int64_t frame_index = 0;
  std::int64_t last_keyframe_frame = 0;
  std::int64_t last_recovery_frame = -1000000;
  int map_keyframes = 0;
  int reference_points_2 = 0;  // reference keyframe points observed by >= 2 keyframes
  int reference_points_3 = 0;  // ... by >= 3
  int inliers = 0;
  bool mapping_idle = true;
  std::optional<MotionSinceKeyFrame> motion;  // empty: unknown (no matched point), the stand-still rule abstains
};

// kStandingStill: ORB-SLAM's rules want a keyframe, the stand-still rule refuses it.
enum class KeyFrameVerdict { kNo, kInsert, kWantedButMappingBusy, kStandingStill };

class KeyFrameDecision {
 public:
  explicit KeyFrameDecision(const KeyFrameDecisionOptions& options) : options_(options) {}
  KeyFrameVerdict Decide(const KeyFrameInputs& in) const;
  // The preconditions of any inserted keyframe (for one the entropy criterion adds): mapping accepts keyframes and
  // the frame is outside the no-keyframe window after a recovery. The frame is tracked: Decide is asked only then.
  bool MayInsert(const KeyFrameInputs& in) const {
    return in.mapping_idle && !InRecoveryWindow(in) && !StandingStill(in);
  }

 private:
  bool StandingStill(const KeyFrameInputs& in) const {
    return in.motion && options_.still_baseline_ratio > 0 && in.inliers >= options_.still_min_inliers &&
           in.motion->baseline_depth_ratio < options_.still_baseline_ratio &&
           in.motion->rotation_deg < options_.still_max_rotation_deg;
  }
  bool InRecoveryWindow(const KeyFrameInputs& in) const {
    return in.frame_index < in.last_recovery_frame + options_.max_frames && in.map_keyframes > options_.max_frames;
  }

  KeyFrameDecisionOptions options_;
};

}  // namespace attslam::tracking
