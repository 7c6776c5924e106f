#include "runtime/mapping/keyframe_culling.h"

#include <vector>

namespace attslam::mapping {

Redundancy CountRedundantPoints(const map::KeyFrame& candidate) {
  Redundancy r;
  for (std::size_t i = 0; i < candidate.points.size(); ++i) {
    const map::MapPoint* p = candidate.points[i];
    if (p == nullptr || p->bad) continue;
    ++r.points;
    if (static_cast<int>(p->observations.size()) <= kRedundancyMinObservers) continue;
    const int level = candidate.data->features.level(i);
    int observers = 0;
    for (const auto& [other, k] : p->observations) {
      if (other == &candidate) continue;
      if (other->data->features.level(k) <= level + 1) ++observers;
      if (observers >= kRedundancyMinObservers) break;
    }
    if (observers >= kRedundancyMinObservers) ++r.redundant;
  }
  return r;
}

int CullRedundantKeyFrames(map::KeyFrame* kf, double redundancy_ratio, map::Map* map) {
  int erased = 0;
  // A copy: erasing a keyframe rewrites the covisibility lists.
  for (map::KeyFrame* candidate : kf->BestCovisible(-1)) {
    if (candidate->bad || candidate->fixed_forever || candidate == kf) continue;
    const Redundancy r = CountRedundantPoints(*candidate);
    if (r.points > 0 && r.redundant > redundancy_ratio * r.points) {
      map->EraseKeyFrame(candidate);
      ++erased;
    }
  }
  return erased;
}

}  // namespace attslam::mapping
