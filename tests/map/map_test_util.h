// Hand-built maps for the map tests: keyframes with a given number of keypoints (levels chosen per keypoint),
// camera centres on a line, and points shared by chosen sets of keyframes. Also the covisibility rule of
// map_types.h written out independently, to check `ordered` against `connections`.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "runtime/map/map_types.h"

namespace attslam::map::test_util {

inline constexpr int kMinWeight = 15;  // the covisibility threshold of map_types.h

// Keyframe data with `n` keypoints at (i, i) px, keypoint i at level levels[i] (0 past the end of `levels`).
inline std::shared_ptr<const KeyFrameData> MakeData(KeyFrameId id, int n, const std::vector<int>& levels = {}) {
  auto d = std::make_shared<KeyFrameData>();
  d->id = id;
  d->frame_index = id * 10;
  d->stamp = id * 1000;
  for (int i = 0; i < n; ++i) {
    kernels::orb::Keypoint kp;
    kp.x = static_cast<float>(i);
    kp.y = static_cast<float>(i);
    kp.level = i < static_cast<int>(levels.size()) ? levels[i] : 0;
    d->features.keypoints.push_back(kp);
    d->features.undistorted.emplace_back(i, i);
    d->features.descriptors.insert(d->features.descriptors.end(), 32, static_cast<std::uint8_t>(i));
  }
  d->weights.assign(n, 1.0f);
  return d;
}

// T_c_w of a camera with identity rotation centred at c: p_c = p_w - c.
inline SE3d PoseWithCentre(const Eigen::Vector3d& c) {
  return SE3d(Eigen::Matrix3d::Identity(), -c);
}

// A map plus a per-keyframe cursor to the next keypoint without a point, so tests can say "these keyframes share
// n new points" without bookkeeping.
class MapBuilder {
 public:
  explicit MapBuilder(int keypoints_per_keyframe = 200, int map_id = 3)
      : map(map_id), keypoints_(keypoints_per_keyframe) {}

  KeyFrame* AddKeyFrame(KeyFrameId id, const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
    KeyFrame* kf = map.AddKeyFrame(MakeData(id, keypoints_), PoseWithCentre(centre));
    next_[kf] = 0;
    return kf;
  }

  // One new point at p_w created by the first of `kfs` and observed by all of them, each at its next free
  // keypoint.
  MapPoint* AddPoint(const std::vector<KeyFrame*>& kfs, const Eigen::Vector3d& p_w = Eigen::Vector3d(0, 0, 5)) {
    MapPoint* p = map.AddPoint(p_w, kfs.front());
    for (KeyFrame* kf : kfs) Map::AddObservation(p, kf, NextKeypoint(kf));
    return p;
  }

  std::vector<MapPoint*> Share(const std::vector<KeyFrame*>& kfs, int n) {
    std::vector<MapPoint*> out;
    for (int i = 0; i < n; ++i) out.push_back(AddPoint(kfs));
    return out;
  }

  int NextKeypoint(KeyFrame* kf) {
    const int k = next_[kf]++;
    if (k >= keypoints_) {
      ADD_FAILURE() << "keyframe " << kf->id() << " has no free keypoint left (" << keypoints_ << ")";
      std::abort();  // AddObservation does not bounds-check
    }
    return k;
  }

  void UpdateAllConnections() {
    for (const auto& kf : map.keyframes()) {
      if (!kf->bad) Map::UpdateConnections(kf.get());
    }
  }

  Map map;

 private:
  int keypoints_;
  std::map<KeyFrame*, int> next_;
};

// The number of good points kf shares with each other keyframe, counted from scratch.
inline std::map<KeyFrameId, int> CountShared(const KeyFrame* kf) {
  std::map<KeyFrameId, int> counts;
  for (const MapPoint* p : kf->points) {
    if (p == nullptr || p->bad) continue;
    for (const auto& [other, i] : p->observations) {
      if (other != kf) ++counts[other->id()];
    }
  }
  return counts;
}

inline std::map<KeyFrameId, int> ConnectionsById(const KeyFrame* kf) {
  std::map<KeyFrameId, int> out;
  for (const auto& [other, w] : kf->connections) out[other->id()] = w;
  return out;
}

inline std::vector<std::pair<KeyFrameId, int>> OrderedById(const KeyFrame* kf) {
  std::vector<std::pair<KeyFrameId, int>> out;
  for (const auto& [other, w] : kf->ordered) out.emplace_back(other->id(), w);
  return out;
}

// The contract of KeyFrame::ordered: the connections with weight >= 15 by descending weight (ties: ascending id),
// or the single best connection (ties: lowest id) when none reaches 15.
inline std::vector<std::pair<KeyFrameId, int>> ExpectedOrdered(const std::map<KeyFrameId, int>& connections) {
  std::vector<std::pair<KeyFrameId, int>> out;
  for (const auto& [id, w] : connections) {
    if (w >= kMinWeight) out.emplace_back(id, w);
  }
  if (out.empty() && !connections.empty()) {
    std::pair<KeyFrameId, int> best = *connections.begin();  // std::map: ascending id, so '>' keeps the lowest
    for (const auto& e : connections) {
      if (e.second > best.second) best = e;
    }
    out.push_back(best);
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) {
    return x.second != y.second ? x.second > y.second : x.first < y.first;
  });
  return out;
}

inline std::string Describe(const std::vector<std::pair<KeyFrameId, int>>& v) {
  std::string s = "[";
  for (const auto& [id, w] : v) s += " (" + std::to_string(id) + "," + std::to_string(w) + ")";
  return s + " ]";
}

}  // namespace attslam::map::test_util
