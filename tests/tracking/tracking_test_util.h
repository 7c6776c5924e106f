// Hand-built inputs for the tracking parts: an undistorted pinhole camera over 752 x 480, frames whose keypoints
// the test places, and a LocalMapSnapshot assembled point by point (observer tables and id maps filled the way
// map/local_map_snapshot.cc fills them). Descriptors and keypoints come from tests/matching/test_frames.h.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "runtime/core/camera.h"
#include "runtime/core/lie.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/tracking/frame_projector.h"
#include "runtime/tracking/tracked_frame.h"
#include "tests/matching/test_frames.h"

namespace attslam::tracking::test_util {

using matching::test_frames::Descriptor;
using matching::test_frames::FlipBits;
using matching::test_frames::kBounds;
using matching::test_frames::RandomDescriptor;

inline constexpr double kFx = 458.0, kFy = 457.0, kCx = 367.0, kCy = 248.0;

inline Camera TestCamera() {
  CameraCalibration c;
  c.width = 752;
  c.height = 480;
  c.fx = kFx;
  c.fy = kFy;
  c.cx = kCx;
  c.cy = kCy;
  Result<Camera> camera = Camera::Create(c);
  EXPECT_TRUE(camera.ok()) << camera.status().ToString();
  return *camera;
}

inline FrameProjector TestProjector() { return FrameProjector::Make(TestCamera(), kBounds); }
inline frontend::ScalePyramid TestPyramid() { return frontend::ScalePyramid::Make(8, 1.2); }

// The pinhole projection written out: (fx x / z + cx, fy y / z + cy) of T_c_w p_w.
inline Eigen::Vector2d Pixel(const SE3d& T_c_w, const Eigen::Vector3d& p_w) {
  const Eigen::Vector3d p = T_c_w * p_w;
  return {kFx * p.x() / p.z() + kCx, kFy * p.y() / p.z() + kCy};
}

// T_c_w of a camera with identity rotation centred at c: p_c = p_w - c.
inline SE3d PoseWithCentre(const Eigen::Vector3d& c) { return SE3d(Eigen::Matrix3d::Identity(), -c); }

// A frame the test fills with AddKeypoint, then Finish (grid, no matches, weights 1).
inline int AddKeypoint(TrackedFrame* f, const Eigen::Vector2d& uv, const Descriptor& d, int level = 0,
                       float angle = 0.0f) {
  return matching::test_frames::AddKeypoint(&f->features, uv, level, angle, d);
}
inline void Finish(TrackedFrame* f) {
  matching::test_frames::BuildGrid(&f->features);
  f->ClearMatches();
  f->weights.assign(f->features.size(), 1.0f);
}

// A snapshot of map `map_id` assembled by hand. Keyframes and points get slots in the order they are added.
class SnapshotBuilder {
 public:
  explicit SnapshotBuilder(int map_id = 0) : snap_(std::make_shared<map::LocalMapSnapshot>()) {
    snap_->map_id = map_id;
  }

  // A keyframe with `features` (its keypoints: MatchKeyFrame reads them; other parts need none). Returns its slot.
  int AddKeyFrame(map::KeyFrameId id, const SE3d& T_c_w, frontend::FrameFeatures features = {}) {
    auto data = std::make_shared<map::KeyFrameData>();
    data->id = id;
    data->frame_index = id * 10;
    data->features = std::move(features);
    data->weights.assign(data->features.size(), 1.0f);
    map::SnapshotKeyFrame kf;
    kf.id = id;
    kf.T_c_w = T_c_w;
    kf.point_slot.assign(data->features.size(), -1);
    kf.data = std::move(data);
    snap_->keyframes.push_back(std::move(kf));
    return static_cast<int>(snap_->keyframes.size()) - 1;
  }

  // A point; normal (unit) and scale-invariance range given by the test. Returns its slot.
  int AddPoint(map::PointId id, const Eigen::Vector3d& p_w, const Descriptor& d = {},
               const Eigen::Vector3d& normal = Eigen::Vector3d::UnitZ(), double min_distance = 0.1,
               double max_distance = 100.0) {
    map::SnapshotPoint p;
    p.id = id;
    p.p_w = p_w;
    p.normal = normal;
    p.min_distance = min_distance;
    p.max_distance = max_distance;
    p.descriptor = d;
    snap_->points.push_back(p);
    observers_.emplace_back();
    return static_cast<int>(snap_->points.size()) - 1;
  }

  // Keypoint `keypoint` of keyframe slot `kf` observes point slot `point` (point_slot grows as needed).
  void Observe(int kf, int keypoint, int point) {
    std::vector<int>& slots = snap_->keyframes[kf].point_slot;
    if (static_cast<int>(slots.size()) <= keypoint) slots.resize(keypoint + 1, -1);
    slots[keypoint] = point;
    observers_[point].push_back(kf);
  }
  // Keyframe slot `kf` sees point slot `point` at its next free keypoint.
  void Observe(int kf, int point) { Observe(kf, static_cast<int>(snap_->keyframes[kf].point_slot.size()), point); }

  map::SnapshotKeyFrame& keyframe(int slot) { return snap_->keyframes[slot]; }
  map::LocalMapSnapshot& snapshot() { return *snap_; }

  // Observer tables, id maps, reference slot (the last keyframe unless set), map totals.
  std::shared_ptr<const map::LocalMapSnapshot> Build() {
    snap_->observer_slots.clear();
    for (std::size_t s = 0; s < snap_->points.size(); ++s) {
      map::SnapshotPoint& p = snap_->points[s];
      p.observer_begin = static_cast<std::uint32_t>(snap_->observer_slots.size());
      p.observer_count = static_cast<std::uint32_t>(observers_[s].size());
      p.num_observations = static_cast<int>(observers_[s].size());
      for (int kf : observers_[s]) snap_->observer_slots.push_back(static_cast<std::uint32_t>(kf));
      snap_->point_slot_by_id[p.id] = static_cast<int>(s);
    }
    for (std::size_t k = 0; k < snap_->keyframes.size(); ++k) snap_->keyframe_slot_by_id[snap_->keyframes[k].id] = static_cast<int>(k);
    if (snap_->reference_slot < 0) snap_->reference_slot = static_cast<int>(snap_->keyframes.size()) - 1;
    if (snap_->map_keyframes == 0) snap_->map_keyframes = static_cast<int>(snap_->keyframes.size());
    snap_->map_points = static_cast<int>(snap_->points.size());
    return snap_;
  }

 private:
  std::shared_ptr<map::LocalMapSnapshot> snap_;
  std::vector<std::vector<int>> observers_;  // per point: observing keyframe slots
};

}  // namespace attslam::tracking::test_util
