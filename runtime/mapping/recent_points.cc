#include "runtime/mapping/recent_points.h"

namespace attslam::mapping {

int RecentPoints::Cull(map::KeyFrameId current, map::Map* map) {
  int erased = 0;
  std::size_t keep = 0;
  for (map::MapPoint* p : points_) {
    bool drop_from_list = false;
    if (p->bad) {
      drop_from_list = true;
    } else if (p->FoundRatio() < kMinFoundRatio) {
      map->ErasePoint(p);
      ++erased;
      drop_from_list = true;
    } else if (current - p->first_keyframe >= 2 && p->observations.size() <= 2) {
      map->ErasePoint(p);
      ++erased;
      drop_from_list = true;
    } else if (current - p->first_keyframe >= 3) {
      drop_from_list = true;
    }
    if (!drop_from_list) points_[keep++] = p;
  }
  points_.resize(keep);
  return erased;
}

}  // namespace attslam::mapping
