#include "runtime/map/local_map_snapshot.h"

#include <algorithm>
#include <unordered_set>

namespace attslam::map {

std::shared_ptr<const LocalMapSnapshot> BuildLocalMapSnapshot(const Map& map, const KeyFrame* newest,
                                                              std::uint64_t version, const SnapshotOptions& options) {
  auto snap = std::make_shared<LocalMapSnapshot>();
  snap->version = version;
  snap->map_id = map.map_id();
  snap->map_keyframes = map.NumGoodKeyFrames();
  snap->map_points = map.NumGoodPoints();

  // Keyframe selection, in priority order: the newest and the most recent keyframes (the path the camera came
  // along, always in), the newest one's covisible window, then the best neighbours of those.
  std::vector<const KeyFrame*> chosen;
  std::unordered_set<const KeyFrame*> seen;
  auto take = [&](const KeyFrame* kf) {
    if (kf == nullptr || kf->bad || static_cast<int>(chosen.size()) >= options.max_keyframes) return;
    if (seen.insert(kf).second) chosen.push_back(kf);
  };
  take(newest);
  const auto& all = map.keyframes();
  int recent = 0;
  for (auto it = all.rbegin(); it != all.rend() && recent < options.recent_keyframes; ++it) {
    if ((*it)->bad) continue;
    take(it->get());
    ++recent;
  }
  for (const auto& [kf, w] : newest->ordered) take(kf);
  const std::size_t first_ring = chosen.size();
  for (std::size_t i = 0; i < first_ring; ++i) {
    int n = 0;
    for (const auto& [kf, w] : chosen[i]->ordered) {
      if (n++ >= options.neighbours_per_keyframe) break;
      take(kf);
    }
  }

  snap->keyframes.resize(chosen.size());
  for (std::size_t s = 0; s < chosen.size(); ++s) snap->keyframe_slot_by_id[chosen[s]->id()] = static_cast<int>(s);
  snap->reference_slot = 0;

  // Points of the chosen keyframes, each once.
  std::unordered_map<const MapPoint*, int> point_slot;
  for (std::size_t s = 0; s < chosen.size(); ++s) {
    const KeyFrame* kf = chosen[s];
    SnapshotKeyFrame& out = snap->keyframes[s];
    out.id = kf->id();
    out.T_c_w = kf->T_c_w;
    out.data = kf->data;
    out.point_slot.assign(kf->points.size(), -1);
    for (std::size_t i = 0; i < kf->points.size(); ++i) {
      const MapPoint* p = kf->points[i];
      if (p == nullptr || p->bad) continue;
      const int nobs = static_cast<int>(p->observations.size());
      if (nobs >= 3) ++out.points_with_3_observations;
      if (nobs >= 2) ++out.points_with_2_observations;
      auto [it, inserted] = point_slot.try_emplace(p, static_cast<int>(snap->points.size()));
      if (inserted) {
        SnapshotPoint sp;
        sp.id = p->id;
        sp.p_w = p->p_w;
        sp.normal = p->normal;
        sp.min_distance = p->min_distance;
        sp.max_distance = p->max_distance;
        sp.descriptor = p->descriptor;
        sp.num_observations = nobs;
        sp.observer_begin = static_cast<std::uint32_t>(snap->observer_slots.size());
        for (const auto& [okf, k] : p->observations) {
          const auto slot = snap->keyframe_slot_by_id.find(okf->id());
          if (slot != snap->keyframe_slot_by_id.end()) {
            snap->observer_slots.push_back(static_cast<std::uint32_t>(slot->second));
          }
        }
        sp.observer_count = static_cast<std::uint32_t>(snap->observer_slots.size()) - sp.observer_begin;
        snap->point_slot_by_id[p->id] = static_cast<int>(snap->points.size());
        snap->points.push_back(sp);
      }
      out.point_slot[i] = it->second;
    }
    for (const auto& [okf, w] : kf->ordered) {
      const auto slot = snap->keyframe_slot_by_id.find(okf->id());
      if (slot != snap->keyframe_slot_by_id.end()) out.covisible.push_back(slot->second);
    }
  }
  return snap;
}

}  // namespace attslam::map
