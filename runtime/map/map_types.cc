#include "runtime/map/map_types.h"

#include <algorithm>
#include <cstdlib>

namespace attslam::map {

namespace {

constexpr int kCovisibilityMinWeight = 15;  // ORB-SLAM's UpdateConnections threshold

// kf->ordered from kf->connections: the edges of weight >= 15 by descending weight (ties: lower id first), or the
// single best edge when none reaches 15. Deterministic, unlike the unordered_map it is built from.
void RebuildOrdered(KeyFrame* kf) {
  kf->ordered.clear();
  std::pair<KeyFrame*, int> best{nullptr, 0};
  auto better = [](const std::pair<KeyFrame*, int>& x, const std::pair<KeyFrame*, int>& y) {
    return x.second != y.second ? x.second > y.second : x.first->id() < y.first->id();
  };
  for (const auto& edge : kf->connections) {
    if (best.first == nullptr || better(edge, best)) best = edge;
    if (edge.second >= kCovisibilityMinWeight) kf->ordered.push_back(edge);
  }
  if (kf->ordered.empty() && best.first != nullptr) kf->ordered.push_back(best);
  std::sort(kf->ordered.begin(), kf->ordered.end(), better);
}

}  // namespace

std::vector<KeyFrame*> KeyFrame::BestCovisible(int n, int min_weight) const {
  std::vector<KeyFrame*> out;
  for (const auto& [kf, w] : ordered) {
    if (w < min_weight) break;
    if (n >= 0 && static_cast<int>(out.size()) >= n) break;
    out.push_back(kf);
  }
  return out;
}

int KeyFrame::NumPointsWithObservations(int min_observations) const {
  int n = 0;
  for (const MapPoint* p : points) {
    if (p != nullptr && !p->bad && static_cast<int>(p->observations.size()) >= min_observations) ++n;
  }
  return n;
}

int MapPoint::ObservationIndex(const KeyFrame* kf) const {
  for (const auto& [k, i] : observations) {
    if (k == kf) return i;
  }
  return -1;
}

KeyFrame* Map::AddKeyFrame(std::shared_ptr<const KeyFrameData> data, const SE3d& T_c_w) {
  auto kf = std::make_unique<KeyFrame>();
  kf->points.assign(data->features.size(), nullptr);
  kf->data = std::move(data);
  kf->T_c_w = T_c_w;
  kf->fixed_forever = keyframes_.empty();
  KeyFrame* raw = kf.get();
  keyframe_by_id_[raw->id()] = raw;
  keyframes_.push_back(std::move(kf));
  ++good_keyframes_;
  return raw;
}

KeyFrame* Map::keyframe(KeyFrameId id) const {
  const auto it = keyframe_by_id_.find(id);
  return it == keyframe_by_id_.end() ? nullptr : it->second;
}

MapPoint* Map::AddPoint(const Eigen::Vector3d& p_w, KeyFrame* reference) {
  auto p = std::make_unique<MapPoint>();
  p->id = static_cast<PointId>(points_.size());
  p->p_w = p_w;
  p->reference = reference;
  p->first_keyframe = reference->id();
  MapPoint* raw = p.get();
  points_.push_back(std::move(p));
  ++good_points_;
  return raw;
}

void Map::AddObservation(MapPoint* point, KeyFrame* kf, int keypoint) {
  kf->points[keypoint] = point;
  if (point->ObservationIndex(kf) < 0) point->observations.emplace_back(kf, keypoint);
}

void Map::EraseObservation(MapPoint* point, KeyFrame* kf) {
  auto& obs = point->observations;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (obs[i].first != kf) continue;
    if (kf->points[obs[i].second] == point) kf->points[obs[i].second] = nullptr;
    obs[i] = obs.back();
    obs.pop_back();
    break;
  }
  if (point->reference == kf && !obs.empty()) point->reference = obs.front().first;
}

void Map::ErasePoint(MapPoint* point) {
  if (point->bad) return;
  point->bad = true;
  for (const auto& [kf, i] : point->observations) {
    if (kf->points[i] == point) kf->points[i] = nullptr;
  }
  point->observations.clear();
  --good_points_;
}

MapPoint* Map::Merge(MapPoint* a, MapPoint* b) {
  if (a == b || b->bad) return a;
  if (a->bad) return b;
  MapPoint* keep = a->observations.size() >= b->observations.size() ? a : b;
  MapPoint* drop = keep == a ? b : a;
  for (const auto& [kf, i] : drop->observations) {
    if (kf->points[i] != drop) continue;
    if (keep->ObservationIndex(kf) < 0) {
      kf->points[i] = keep;
      keep->observations.emplace_back(kf, i);
    } else {
      kf->points[i] = nullptr;  // kf already sees `keep` at another keypoint
    }
  }
  keep->visible += drop->visible;
  keep->found += drop->found;
  drop->observations.clear();
  drop->bad = true;
  drop->replaced_by = keep;
  --good_points_;
  return keep;
}

SE3d KeyFrame::FinalPose() const {
  // Parents are keyframes that were good when the child was erased, so they are erased later if at all: the chain
  // has no cycle and ends at a good keyframe or one erased without a neighbour.
  SE3d T_c_x;
  const KeyFrame* kf = this;
  while (kf->bad && kf->parent != nullptr) {
    T_c_x = T_c_x * kf->T_c_parent;
    kf = kf->parent;
  }
  return T_c_x * kf->T_c_w;
}

void Map::EraseKeyFrame(KeyFrame* kf) {
  if (kf->bad || kf->fixed_forever) return;
  kf->bad = true;
  // The parent: the nearest good neighbour in time rather than the heaviest edge, which early on is keyframe 1 or 2
  // of the map, seconds away (a relative pose over a long span keeps more of the map's distortion at this moment).
  for (const auto& [other, w] : kf->ordered) {
    if (other->bad) continue;
    const auto gap = [kf](const KeyFrame* o) { return std::llabs(o->data->frame_index - kf->data->frame_index); };
    if (kf->parent == nullptr || gap(other) < gap(kf->parent)) kf->parent = other;
  }
  if (kf->parent != nullptr) kf->T_c_parent = kf->T_c_w * kf->parent->T_c_w.inverse();
  for (std::size_t i = 0; i < kf->points.size(); ++i) {
    if (kf->points[i] != nullptr && !kf->points[i]->bad)
      kf->points_at_erase.emplace_back(static_cast<int>(i), kf->points[i]);
  }
  for (auto& [other, w] : kf->connections) {
    other->connections.erase(kf);
    RebuildOrdered(other);
  }
  kf->connections.clear();
  kf->ordered.clear();
  for (std::size_t i = 0; i < kf->points.size(); ++i) {
    MapPoint* p = kf->points[i];
    if (p == nullptr) continue;
    EraseObservation(p, kf);
    // A point left with a single view has no depth any more (ORB-SLAM discards at <= 2 observations, counting a
    // stereo view twice; a monocular point with one view is the same case).
    if (p->observations.size() < 2) ErasePoint(p);
  }
  --good_keyframes_;
}

void Map::UpdateConnections(KeyFrame* kf) {
  std::unordered_map<KeyFrame*, int> counts;
  for (const MapPoint* p : kf->points) {
    if (p == nullptr || p->bad) continue;
    for (const auto& [other, i] : p->observations) {
      if (other != kf && !other->bad) ++counts[other];
    }
  }
  // Neighbours it no longer shares points with lose the edge; the others get the new weight.
  for (auto& [other, w] : kf->connections) {
    if (counts.count(other) == 0) {
      other->connections.erase(kf);
      RebuildOrdered(other);
    }
  }
  kf->connections = std::move(counts);
  RebuildOrdered(kf);
  for (const auto& [other, w] : kf->connections) {
    other->connections[kf] = w;
    RebuildOrdered(other);
  }
}

void Map::UpdatePointGeometry(MapPoint* point, const frontend::ScalePyramid& pyramid) {
  if (point->bad || point->observations.empty() || point->reference == nullptr) return;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const auto& [kf, i] : point->observations) {
    const Eigen::Vector3d ray = point->p_w - kf->center();
    const double n = ray.norm();
    if (n > 0) normal += ray / n;
  }
  if (normal.norm() > 0) point->normal = normal.normalized();
  const int ref_index = point->ObservationIndex(point->reference);
  const int level = ref_index >= 0 ? point->reference->data->features.level(ref_index) : 0;
  const double distance = (point->p_w - point->reference->center()).norm();
  point->max_distance = distance * pyramid.scale[level];
  point->min_distance = point->max_distance / pyramid.scale[pyramid.levels - 1];
}

}  // namespace attslam::map
