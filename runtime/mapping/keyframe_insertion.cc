#include "runtime/mapping/keyframe_insertion.h"

namespace attslam::mapping {

map::KeyFrame* InsertKeyFrame(const map::NewKeyFrameMessage& message, PointRefresher* refresher, map::Map* map) {
  map::KeyFrame* kf = map->AddKeyFrame(message.data, message.T_c_w);
  for (const map::PointVisibility& v : message.visibility) {
    map::MapPoint* p = map->point(v.id);
    if (p == nullptr || p->bad) continue;
    p->visible += v.visible;
    p->found += v.found;
  }
  for (std::size_t i = 0; i < message.point_ids.size(); ++i) {
    if (message.point_ids[i] == map::kNoId) continue;
    map::MapPoint* p = map->point(message.point_ids[i]);
    if (p == nullptr || p->bad || p->ObservationIndex(kf) >= 0) continue;
    map::Map::AddObservation(p, kf, static_cast<int>(i));
    refresher->Refresh(p);
  }
  map::Map::UpdateConnections(kf);
  return kf;
}

InitialKeyFrames InsertInitialMap(const map::InitialMapMessage& message, PointRefresher* refresher, map::Map* map) {
  InitialKeyFrames out;
  out.kf1 = map->AddKeyFrame(message.kf1, SE3d());
  out.kf2 = map->AddKeyFrame(message.kf2, message.T_c2_w);
  for (std::size_t i = 0; i < message.points_w.size(); ++i) {
    map::MapPoint* p = map->AddPoint(message.points_w[i], out.kf2);
    map::Map::AddObservation(p, out.kf1, message.keypoints[i].first);
    map::Map::AddObservation(p, out.kf2, message.keypoints[i].second);
    refresher->Refresh(p);
  }
  map::Map::UpdateConnections(out.kf1);
  map::Map::UpdateConnections(out.kf2);
  return out;
}

void ScaleInitialMap(double median_depth, map::KeyFrame* kf2, const std::vector<map::MapPoint*>& points) {
  const double inv_median = 1.0 / median_depth;
  kf2->T_c_w.translation() *= inv_median;
  for (map::MapPoint* p : points) {
    if (p->bad) continue;
    p->p_w *= inv_median;
  }
}

}  // namespace attslam::mapping
