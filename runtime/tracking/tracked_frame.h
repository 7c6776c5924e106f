// The frame tracking works on: its features, its matches to snapshot points, its pose. Reused from frame to frame
// (Tracker keeps the current and the last one and swaps them), so once its vectors have grown to a frame's size
// nothing here allocates.
//
// Matches refer to the snapshot the frame was tracked against: point_slot[k] is the slot of keypoint k's point in
// that LocalMapSnapshot (-1: none). StoreIds records the points' ids once the frame is tracked, so that its
// matches can move to a newer snapshot (CarryMatches), where slots differ.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "runtime/core/lie.h"
#include "runtime/core/trajectory.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/map/map_types.h"

namespace attslam::tracking {

struct TrackedFrame {
  std::int64_t index = 0;
  TimestampNs stamp = 0;
  frontend::FrameFeatures features;
  // Per keypoint: the weight of its reprojection term in pose refinement and, once the frame is a keyframe, in
  // bundle adjustment. 1 in the ORB-SLAM baseline; the seam where a saliency source puts w = (p + b) / 255.
  std::vector<float> weights;
  std::vector<int> point_slot;         // per keypoint: slot in the snapshot, or -1
  std::vector<map::PointId> point_id;  // per keypoint: the id behind point_slot (StoreIds), or kNoId
  std::vector<std::uint8_t> outlier;   // per keypoint
  SE3d T_c_w;

  // No matches: point_slot all -1, outlier all 0 (sized to the features).
  void ClearMatches();
  // point_id of every inlier match (outliers and unmatched: kNoId).
  void StoreIds(const map::LocalMapSnapshot& snapshot);
  // Re-slots the matches into `snapshot`, a newer snapshot of the same map, by the ids StoreIds recorded; points
  // it does not hold (culled, merged, out of the local window) are dropped.
  void CarryMatches(const map::LocalMapSnapshot& snapshot);
  // Inlier matches.
  int NumMatches() const;
};

// Keyframe ids: tracking assigns them, one counter across maps and resets (map_types.h).
class KeyFrameIds {
 public:
  map::KeyFrameId Next() { return next_++; }
  map::KeyFrameId peek() const { return next_; }

 private:
  map::KeyFrameId next_ = 0;
};

// The immutable data of a keyframe made from `frame`: a copy of its features and weights, id `id`.
std::shared_ptr<map::KeyFrameData> MakeKeyFrameData(const TrackedFrame& frame, map::KeyFrameId id);

}  // namespace attslam::tracking
