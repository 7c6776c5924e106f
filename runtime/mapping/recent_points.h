// Recent-point culling, ORB-SLAM's MapPointCulling: points created by triangulation are on probation for three
// keyframes, and dropped when tracking rarely finds them or no third keyframe confirms them.
#pragma once

#include <span>
#include <vector>

#include "runtime/map/map_types.h"

namespace attslam::mapping {

class RecentPoints {
 public:
  static constexpr double kMinFoundRatio = 0.25;

  void Add(map::MapPoint* point) { points_.push_back(point); }
  void Clear() { points_.clear(); }
  std::span<map::MapPoint* const> points() const { return points_; }

  // On the arrival of keyframe `current`, for each point on probation, in the order they were added (created by
  // keyframe first_keyframe; keyframe ids count consecutively, so "two keyframes later" is an id difference):
  //   already bad                                    -> leaves the list;
  //   found / visible < 0.25                         -> erased from *map;
  //   current - first >= 2 and <= 2 observations     -> erased (no third keyframe confirmed it);
  //   current - first >= 3                           -> leaves the list: survived its probation;
  //   otherwise                                      -> stays.
  // Returns the number of points erased.
  int Cull(map::KeyFrameId current, map::Map* map);

 private:
  std::vector<map::MapPoint*> points_;
};

}  // namespace attslam::mapping
