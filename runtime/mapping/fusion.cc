#include "runtime/mapping/fusion.h"

#include <unordered_set>

namespace attslam::mapping {

PointFuser::PointFuser(const Camera& camera, const frontend::ScalePyramid& pyramid, kernels::Isa isa, int neighbours,
                       int second_neighbours)
    : camera_(camera),
      pyramid_(pyramid),
      matcher_(kernels::orb::SelectHammingKernels(isa)),
      neighbours_(neighbours),
      second_neighbours_(second_neighbours) {}

std::vector<map::KeyFrame*> PointFuser::Targets(map::KeyFrame* kf) const {
  std::vector<map::KeyFrame*> targets;
  std::unordered_set<map::KeyFrame*> seen{kf};  // membership only: the order is that of the vectors
  for (map::KeyFrame* n : kf->BestCovisible(neighbours_)) {
    if (n->bad || !seen.insert(n).second) continue;
    targets.push_back(n);
  }
  const std::size_t first = targets.size();
  for (std::size_t i = 0; i < first; ++i) {
    for (map::KeyFrame* n2 : targets[i]->BestCovisible(second_neighbours_)) {
      if (n2->bad || !seen.insert(n2).second) continue;
      targets.push_back(n2);
    }
  }
  return targets;
}

std::optional<matching::FuseCandidate> PointFuser::Project(const map::MapPoint& p, const SE3d& T_c_w,
                                                           const Eigen::Vector3d& centre, const ImageBounds& b) const {
  const Eigen::Vector3d p_c = T_c_w * p.p_w;
  if (p_c.z() <= 0) return std::nullopt;
  const Eigen::Vector2d uv(camera_.fx() * p_c.x() / p_c.z() + camera_.cx(),
                           camera_.fy() * p_c.y() / p_c.z() + camera_.cy());
  if (uv.x() < b.min_x || uv.x() >= b.max_x || uv.y() < b.min_y || uv.y() >= b.max_y) return std::nullopt;
  const Eigen::Vector3d ray = p.p_w - centre;
  const double distance = ray.norm();
  if (distance < kMinDistanceFactor * p.min_distance || distance > kMaxDistanceFactor * p.max_distance) {
    return std::nullopt;
  }
  if (ray.dot(p.normal) < kMinViewingCos * distance) return std::nullopt;
  const int level = pyramid_.PredictLevel(distance, p.max_distance);
  matching::FuseCandidate c;
  c.p_c = p_c;
  c.uv = uv;
  c.radius = kRadiusFactor * pyramid_.scale[level];
  c.predicted_level = level;
  c.descriptor = p.descriptor.data();
  return c;
}

int PointFuser::Fuse(map::KeyFrame* target, const std::vector<map::MapPoint*>& points, map::Map* map) {
  const SE3d& T = target->T_c_w;
  const Eigen::Vector3d O = target->center();
  const ImageBounds& bounds = target->data->features.grid.bounds;
  candidates_.clear();
  candidate_points_.clear();
  for (map::MapPoint* p : points) {
    if (p == nullptr || p->bad || p->ObservationIndex(target) >= 0) continue;
    const std::optional<matching::FuseCandidate> c = Project(*p, T, O, bounds);
    if (!c) continue;
    candidates_.push_back(*c);
    candidate_points_.push_back(p);
  }
  matcher_.FuseSearch(target->data->features, pyramid_, candidates_, &best_);
  int fused = 0;
  for (std::size_t c = 0; c < candidate_points_.size(); ++c) {
    const int k = best_[c];
    map::MapPoint* p = candidate_points_[c];
    if (k < 0 || p->bad || p->ObservationIndex(target) >= 0) continue;
    map::MapPoint* existing = target->points[k];
    if (existing != nullptr && !existing->bad) {
      map->Merge(existing, p);
    } else {
      map::Map::AddObservation(p, target, k);
    }
    ++fused;
  }
  return fused;
}

int PointFuser::FuseWithNeighbours(map::KeyFrame* kf, PointRefresher* refresher, map::Map* map) {
  const std::vector<map::KeyFrame*> targets = Targets(kf);
  int fused = 0;
  // A copy: merging into a target can rewrite kf->points.
  const std::vector<map::MapPoint*> points = kf->points;
  for (map::KeyFrame* t : targets) fused += Fuse(t, points, map);
  std::vector<map::MapPoint*> theirs;
  std::unordered_set<map::MapPoint*> unique;  // membership only
  for (map::KeyFrame* t : targets) {
    for (map::MapPoint* p : t->points) {
      if (p != nullptr && !p->bad && unique.insert(p).second) theirs.push_back(p);
    }
  }
  fused += Fuse(kf, theirs, map);
  for (map::MapPoint* p : kf->points) {
    if (p == nullptr || p->bad) continue;
    refresher->Refresh(p);
  }
  map::Map::UpdateConnections(kf);
  return fused;
}

}  // namespace attslam::mapping
