// What tracking sees of the map: an immutable, versioned copy of the local map that mapping publishes after each
// keyframe (pipeline/snapshot_mailbox.h swaps it in atomically). Tracking reads it without any lock; mapping goes
// on editing its own Map meanwhile.
//
// Contents: the keyframes around the newest one (its covisible window, their best neighbours, and the most recent
// keyframes), every good point they observe, and index tables between them. Points and keyframes refer to each
// other by slot (index into the vectors here); ids identify them across snapshots (a point keeps its id while it
// lives; a frame's matches are carried to a newer snapshot by id).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "runtime/core/lie.h"
#include "runtime/map/map_types.h"

namespace attslam::map {

struct SnapshotPoint {
  PointId id = kNoId;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double min_distance = 0, max_distance = 0;
  std::array<std::uint8_t, 32> descriptor{};
  int num_observations = 0;
  // Keyframes (snapshot slots) that observe it: observer_slots[observer_begin .. observer_begin + observer_count).
  std::uint32_t observer_begin = 0, observer_count = 0;
};

struct SnapshotKeyFrame {
  KeyFrameId id = kNoId;
  SE3d T_c_w;
  std::shared_ptr<const KeyFrameData> data;
  std::vector<int> point_slot;  // per keypoint: slot in LocalMapSnapshot::points, or -1
  std::vector<int> covisible;   // keyframe slots in this snapshot, by descending covisibility weight
  int points_with_3_observations = 0;  // ORB-SLAM's reference "tracked points" for the keyframe decision
  int points_with_2_observations = 0;  // (it uses 2 when the map has at most 2 keyframes)
};

struct LocalMapSnapshot {
  std::uint64_t version = 0;  // increases with every publish
  int map_id = 0;             // a reset starts a new map with a new id
  int reference_slot = -1;    // the newest keyframe
  std::vector<SnapshotKeyFrame> keyframes;
  std::vector<SnapshotPoint> points;
  std::vector<std::uint32_t> observer_slots;
  std::unordered_map<PointId, int> point_slot_by_id;
  std::unordered_map<KeyFrameId, int> keyframe_slot_by_id;
  int map_keyframes = 0;  // whole-map totals, for statistics
  int map_points = 0;

  int PointSlot(PointId id) const {
    const auto it = point_slot_by_id.find(id);
    return it == point_slot_by_id.end() ? -1 : it->second;
  }
  int KeyFrameSlot(KeyFrameId id) const {
    const auto it = keyframe_slot_by_id.find(id);
    return it == keyframe_slot_by_id.end() ? -1 : it->second;
  }
};

struct SnapshotOptions {
  int recent_keyframes = 10;     // the newest keyframes are always in
  int neighbours_per_keyframe = 10;
  int max_keyframes = 80;        // ORB-SLAM's local map holds at most 80 keyframes
};

// Builds the snapshot around `newest` (which must be a good keyframe of `map`).
std::shared_ptr<const LocalMapSnapshot> BuildLocalMapSnapshot(const Map& map, const KeyFrame* newest,
                                                              std::uint64_t version, const SnapshotOptions& options);

}  // namespace attslam::map
