// Keyframe bookkeeping of tracking: the reference keyframe, when the last keyframe was made, and turning a
// tracked frame into a keyframe (ORB-SLAM's mpReferenceKF, mnLastKeyFrameId, NeedNewKeyFrame's inputs and
// CreateNewKeyFrame).
//
// Reference keyframe: the keyframe the frame is tracked against. Set by initialisation (keyframe 2), by the local
// map (the keyframe sharing the most points with the frame), and by inserting a keyframe (the new one). In a
// snapshot it is found by id; when the snapshot does not hold it (culled, or out of the local window), the
// snapshot's newest keyframe stands in.
//
// It also keeps the entropy criterion's state (entropy_criterion.h): H_{k+1} of the last keyframe k, taken again
// whenever a keyframe is made, cleared when the map is given up.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "kernels/ba/pose_optimizer.h"
#include "runtime/core/lie.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/map/messages.h"
#include "runtime/tracking/entropy_criterion.h"
#include "runtime/tracking/keyframe_decision.h"
#include "runtime/tracking/tracked_frame.h"

namespace attslam::tracking {

// A verdict and what the entropy criterion did to ORB-SLAM's.
struct KeyFrameChoice {
  KeyFrameVerdict verdict = KeyFrameVerdict::kNo;
  EntropyEffect entropy = EntropyEffect::kNone;
};

class KeyFrameInserter {
 public:
  explicit KeyFrameInserter(const KeyFrameDecisionOptions& options, const EntropyKeyFrameOptions& entropy = {})
      : decision_(options), entropy_options_(entropy) {}

  map::KeyFrameId reference() const { return reference_; }
  void set_reference(map::KeyFrameId id) { reference_ = id; }
  std::int64_t last_keyframe_frame() const { return last_keyframe_frame_; }
  // Frame `frame_index` became keyframe `id` at pose T_c_w outside Insert (initialisation); it is now the
  // reference.
  void KeyFrameMade(std::int64_t frame_index, map::KeyFrameId id, const SE3d& T_c_w) {
    last_keyframe_frame_ = frame_index;
    last_keyframe_T_c_w_ = T_c_w;
    reference_ = id;
    entropy_.KeyFrameMade(frame_index);
  }
  // The map was given up: no reference keyframe, no H_{k+1}.
  void MapReset() {
    reference_ = map::kNoId;
    last_keyframe_T_c_w_.reset();
    entropy_.Clear();
  }

  // The pose entropy of tracked frame `frame_index`, from its last pose-only solve (entropy_criterion.h). Called
  // once per tracked frame, before Decide; the first call after a keyframe sets H_{k+1}.
  FrameEntropy ObserveEntropy(std::int64_t frame_index, const kernels::ba::PoseOptimizerResult& pose) {
    return entropy_.Observe(frame_index, pose);
  }

  // Slot of the reference keyframe in `snapshot` (see above); -1 without a snapshot of map `map_id` or with an
  // empty one.
  int ReferenceSlot(const map::LocalMapSnapshot* snapshot, int map_id) const;

  // The keyframe decision for `frame`, tracked with `inliers` inliers against the reference keyframe `reference`
  // of a map of `map_keyframes` keyframes: ORB-SLAM's rules (keyframe_decision.h), then the entropy criterion with
  // the frame's `alpha` (ObserveEntropy; empty: it abstains).
  // `motion` (MotionSince): how far the frame is from the last keyframe, for the stand-still rule; empty: unknown.
  KeyFrameChoice Decide(const TrackedFrame& frame, const map::SnapshotKeyFrame& reference, int map_keyframes,
                        int inliers, bool mapping_idle, std::optional<double> alpha, std::int64_t last_recovery_frame,
                        std::optional<MotionSinceKeyFrame> motion = std::nullopt) const;

  // The frame's motion since the last keyframe made (its pose when it was made): the baseline over the median
  // depth of the frame's matched points of `snapshot` in the frame, and the rotation. Empty when the frame has no
  // matched point in front of it, or no keyframe was made in this map yet.
  std::optional<MotionSinceKeyFrame> MotionSince(const TrackedFrame& frame, const map::LocalMapSnapshot& snapshot);

  // Makes `frame` (tracked against `snapshot`) keyframe ids->Next() of map `map_id`: the message carries its
  // data, pose and per-keypoint matched point ids (kNoId where none); the caller adds the visibility counts. The
  // new keyframe becomes the reference.
  map::NewKeyFrameMessage Insert(int map_id, const TrackedFrame& frame, const map::LocalMapSnapshot& snapshot,
                                 KeyFrameIds* ids);

 private:
  KeyFrameDecision decision_;
  EntropyKeyFrameOptions entropy_options_;
  EntropyReference entropy_;
  map::KeyFrameId reference_ = map::kNoId;
  std::int64_t last_keyframe_frame_ = -1;
  std::optional<SE3d> last_keyframe_T_c_w_;
  std::vector<double> depths_;  // MotionSince's scratch
};

}  // namespace attslam::tracking
