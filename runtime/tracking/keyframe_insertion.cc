#include "runtime/tracking/keyframe_insertion.h"

namespace attslam::tracking {

int KeyFrameInserter::ReferenceSlot(const map::LocalMapSnapshot* snapshot, int map_id) const {
  if (snapshot == nullptr || snapshot->map_id != map_id || snapshot->keyframes.empty()) return -1;
  const int slot = snapshot->KeyFrameSlot(reference_);
  return slot >= 0 ? slot : snapshot->reference_slot;
}

KeyFrameChoice KeyFrameInserter::Decide(const TrackedFrame& frame, const map::SnapshotKeyFrame& reference,
                                        int map_keyframes, int inliers, bool mapping_idle, std::optional<double> alpha,
                                        std::int64_t last_recovery_frame) const {
  KeyFrameInputs in;
  in.frame_index = frame.index;
  in.last_keyframe_frame = last_keyframe_frame_;
  in.last_recovery_frame = last_recovery_frame;
  in.map_keyframes = map_keyframes;
  in.reference_points_2 = reference.points_with_2_observations;
  in.reference_points_3 = reference.points_with_3_observations;
  in.inliers = inliers;
  in.mapping_idle = mapping_idle;
  KeyFrameChoice choice;
  choice.verdict = ApplyEntropyCriterion(entropy_options_, decision_.Decide(in), alpha, decision_.MayInsert(in),
                                         &choice.entropy);
  return choice;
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
  KeyFrameMade(frame.index, id);
  return message;
}

}  // namespace attslam::tracking
