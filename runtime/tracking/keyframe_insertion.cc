#include "runtime/tracking/keyframe_insertion.h"

#include <algorithm>
#include <numbers>

#include <Eigen/Geometry>

namespace attslam::tracking {

int KeyFrameInserter::ReferenceSlot(const map::LocalMapSnapshot* snapshot, int map_id) const {
  if (snapshot == nullptr || snapshot->map_id != map_id || snapshot->keyframes.empty()) return -1;
  const int slot = snapshot->KeyFrameSlot(reference_);
  return slot >= 0 ? slot : snapshot->reference_slot;
}

KeyFrameChoice KeyFrameInserter::Decide(const TrackedFrame& frame, const map::SnapshotKeyFrame& reference,
                                        int map_keyframes, int inliers, bool mapping_idle, std::optional<double> alpha,
                                        std::int64_t last_recovery_frame,
                                        std::optional<MotionSinceKeyFrame> motion) const {
  KeyFrameInputs in;
  in.frame_index = frame.index;
  in.last_keyframe_frame = last_keyframe_frame_;
  in.last_recovery_frame = last_recovery_frame;
  in.map_keyframes = map_keyframes;
  in.reference_points_2 = reference.points_with_2_observations;
  in.reference_points_3 = reference.points_with_3_observations;
  in.inliers = inliers;
  in.mapping_idle = mapping_idle;
  in.motion = motion;
  KeyFrameChoice choice;
  choice.verdict = ApplyEntropyCriterion(entropy_options_, decision_.Decide(in), alpha, decision_.MayInsert(in),
                                         &choice.entropy);
  return choice;
}

std::optional<MotionSinceKeyFrame> KeyFrameInserter::MotionSince(const TrackedFrame& frame,
                                                                  const map::LocalMapSnapshot& snapshot) {
  if (!last_keyframe_T_c_w_) return std::nullopt;
  depths_.clear();
  for (const int s : frame.point_slot) {
    if (s < 0) continue;
    const double z = (frame.T_c_w * snapshot.points[s].p_w).z();
    if (z > 0) depths_.push_back(z);
  }
  if (depths_.empty()) return std::nullopt;
  const auto mid = depths_.begin() + static_cast<std::ptrdiff_t>(depths_.size() / 2);
  std::nth_element(depths_.begin(), mid, depths_.end());
  // T_c_w maps the world into the camera, so the camera centre is the translation of T_c_w^-1; the relative
  // pose's rotation is the turn between the two views.
  const SE3d relative = frame.T_c_w * last_keyframe_T_c_w_->inverse();
  const Eigen::Vector3d centre = frame.T_c_w.inverse().translation();
  const Eigen::Vector3d keyframe_centre = last_keyframe_T_c_w_->inverse().translation();
  MotionSinceKeyFrame m;
  m.baseline_depth_ratio = (centre - keyframe_centre).norm() / *mid;
  m.rotation_deg = Eigen::AngleAxisd(relative.unit_quaternion()).angle() * 180.0 / std::numbers::pi;
  return m;
}

map::NewKeyFrameMessage KeyFrameInserter::Insert(int map_id, const TrackedFrame& frame,
                                                 const map::LocalMapSnapshot& snapshot, KeyFrameIds* ids) {
  map::NewKeyFrameMessage message;
  message.map_id = map_id;
  const map::KeyFrameId id = ids->Next();
  message.data = MakeKeyFrameData(frame, id);
  message.T_c_w = frame.T_c_w;
  message.point_ids.assign(frame.point_slot.size(), map::kNoId);
  for (std::size_t k = 0; k < frame.point_slot.size(); ++k) {
    const int s = frame.point_slot[k];
    if (s >= 0) message.point_ids[k] = snapshot.points[s].id;
  }
  KeyFrameMade(frame.index, id, frame.T_c_w);
  return message;
}

}  // namespace attslam::tracking
