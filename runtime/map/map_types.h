// The map that local mapping owns and writes: keyframes, map points, observations and the covisibility graph.
//
// Ownership: one Map per mapping stage, mutated only by that stage's thread. Tracking never sees these objects; it
// reads LocalMapSnapshot (local_map_snapshot.h), an immutable copy of the local part that mapping publishes.
// Objects are never freed while the map lives: culling marks them bad and unlinks them (ORB-SLAM's SetBadFlag), so
// a raw pointer held during one mapping step stays valid. Keyframe ids are global (tracking assigns them, and they
// keep counting across resets); point ids are per map, dense, never reused: id == index in storage.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "runtime/core/lie.h"
#include "runtime/core/trajectory.h"
#include "runtime/frontend/frame_features.h"

namespace attslam::map {

using KeyFrameId = std::int64_t;
using PointId = std::int64_t;
inline constexpr std::int64_t kNoId = -1;

// What a keyframe saw: fixed when tracking creates it, then shared (never copied) by the map and the snapshots.
struct KeyFrameData {
  KeyFrameId id = kNoId;
  std::int64_t frame_index = 0;  // index of the frame in the input sequence
  TimestampNs stamp = 0;
  frontend::FrameFeatures features;
  // Per-keypoint weight of its reprojection term in bundle adjustment: 1 in the ORB-SLAM baseline, the saliency
  // weight w = (p + b) / 255 in Attention-SLAM. The seam where saliency sources plug in.
  std::vector<float> weights;
};

struct MapPoint;

struct KeyFrame {
  std::shared_ptr<const KeyFrameData> data;
  SE3d T_c_w;
  std::vector<MapPoint*> points;  // per keypoint, nullptr where none
  // Covisibility: keyframes sharing at least one point, with the number shared; `ordered` keeps those with
  // weight >= 15 (or the single best when none reaches it) by descending weight, as ORB-SLAM's UpdateConnections.
  std::unordered_map<KeyFrame*, int> connections;
  std::vector<std::pair<KeyFrame*, int>> ordered;
  bool bad = false;
  bool fixed_forever = false;  // the first keyframe of a map: the gauge, never culled
  // Set when it is erased (culled): the good keyframe of its `ordered` list nearest to it in frame index
  // then, the heavier edge on a tie, and its pose relative to it, T_c_parent = T_c_w T_parent_w^-1. Its final pose is
  // T_c_parent times the parent's final pose (ORB-SLAM's SaveTrajectory walks the same chain), so the frames tracked
  // against it follow later corrections of the map.
  KeyFrame* parent = nullptr;
  SE3d T_c_parent;
  // Also set when it is erased: the (keypoint, point) pairs it observed then, so that its final pose can be solved
  // again against where those points end up (mapping/final_poses.h).
  std::vector<std::pair<int, MapPoint*>> points_at_erase;

  KeyFrameId id() const { return data->id; }
  // T_c_w, or for an erased keyframe the pose its parent chain gives (its own last T_c_w without a parent).
  SE3d FinalPose() const;
  Eigen::Vector3d center() const { return T_c_w.inverse().translation(); }
  // The best `n` covisible keyframes (all when n < 0) with weight >= min_weight.
  std::vector<KeyFrame*> BestCovisible(int n, int min_weight = 0) const;
  int NumPointsWithObservations(int min_observations) const;
};

struct MapPoint {
  PointId id = kNoId;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // mean viewing direction (point minus camera centres), unit
  double min_distance = 0, max_distance = 0;           // scale-invariance range (ORB-SLAM's UpdateNormalAndDepth)
  std::array<std::uint8_t, 32> descriptor{};           // the most distinctive of its observations
  std::vector<std::pair<KeyFrame*, int>> observations;  // (keyframe, keypoint index)
  KeyFrame* reference = nullptr;                        // the keyframe that created it
  KeyFrameId first_keyframe = kNoId;
  int visible = 1;  // frames whose frustum held it, and frames that matched it (tracking's counts): culling
  int found = 1;    // drops recent points found in less than 25 % of the frames that should have seen them
  bool bad = false;
  MapPoint* replaced_by = nullptr;  // the point it was merged into (Map::Merge), if it was

  double FoundRatio() const { return static_cast<double>(found) / visible; }
  int ObservationIndex(const KeyFrame* kf) const;  // keypoint index in kf, or -1
};

class Map {
 public:
  explicit Map(int map_id) : map_id_(map_id) {}
  Map(const Map&) = delete;
  Map& operator=(const Map&) = delete;

  int map_id() const { return map_id_; }

  KeyFrame* AddKeyFrame(std::shared_ptr<const KeyFrameData> data, const SE3d& T_c_w);
  MapPoint* AddPoint(const Eigen::Vector3d& p_w, KeyFrame* reference);
  // Links point <-> keyframe keypoint (both directions).
  static void AddObservation(MapPoint* point, KeyFrame* kf, int keypoint);
  static void EraseObservation(MapPoint* point, KeyFrame* kf);
  // Marks the point bad and unlinks it from every keyframe.
  void ErasePoint(MapPoint* point);
  // Keeps the point with more observations; the other's observations move to it where its keyframes have no
  // observation of the survivor yet, and the other is erased. Returns the survivor (geometry not yet updated).
  MapPoint* Merge(MapPoint* a, MapPoint* b);
  // Marks the keyframe bad, unlinks its points and connections (ORB-SLAM's SetBadFlag without the spanning tree,
  // which arrives with loop closing).
  void EraseKeyFrame(KeyFrame* kf);

  // Recomputes kf's covisibility from its points and updates the reverse edges (ORB-SLAM's UpdateConnections).
  static void UpdateConnections(KeyFrame* kf);
  // Normal and scale-invariance range of a point from its observations (ORB-SLAM's UpdateNormalAndDepth):
  // normal = mean of the unit rays from the camera centres; with d the distance to the reference keyframe's
  // centre and l its keypoint's level, max_distance = d s^l, min_distance = max_distance / s^(levels - 1).
  static void UpdatePointGeometry(MapPoint* point, const frontend::ScalePyramid& pyramid);

  // nullptr for an id this map does not hold.
  KeyFrame* keyframe(KeyFrameId id) const;
  MapPoint* point(PointId id) const {
    return id >= 0 && static_cast<std::size_t>(id) < points_.size() ? points_[static_cast<std::size_t>(id)].get()
                                                                     : nullptr;
  }
  const std::vector<std::unique_ptr<KeyFrame>>& keyframes() const { return keyframes_; }  // in insertion order
  const std::vector<std::unique_ptr<MapPoint>>& points() const { return points_; }
  int NumGoodKeyFrames() const { return good_keyframes_; }
  int NumGoodPoints() const { return good_points_; }

 private:
  int map_id_;
  std::vector<std::unique_ptr<KeyFrame>> keyframes_;
  std::unordered_map<KeyFrameId, KeyFrame*> keyframe_by_id_;
  std::vector<std::unique_ptr<MapPoint>> points_;
  int good_keyframes_ = 0;
  int good_points_ = 0;
};

}  // namespace attslam::map
