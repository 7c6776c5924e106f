// Fusion, ORB-SLAM's SearchInNeighbors: the new keyframe's points are projected into its neighbours and theirs
// into it; a match with a keypoint that has a point merges the two points, one without adds an observation.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "kernels/common/isa.h"
#include "runtime/core/camera.h"
#include "runtime/core/lie.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/map_types.h"
#include "runtime/mapping/point_refresh.h"
#include "runtime/matching/matcher.h"

namespace attslam::mapping {

class PointFuser {
 public:
  static constexpr double kMinDistanceFactor = 0.8;  // distance in [0.8 min_distance, 1.2 max_distance]
  static constexpr double kMaxDistanceFactor = 1.2;
  static constexpr double kMinViewingCos = 0.5;  // within 60 degrees of the point's mean viewing direction
  static constexpr double kRadiusFactor = 3.0;   // search radius 3 s^level px (ORB-SLAM's Fuse th = 3)

  PointFuser(const Camera& camera, const frontend::ScalePyramid& pyramid, kernels::Isa isa, int neighbours,
             int second_neighbours);

  // The fusion targets of kf: its best `neighbours` covisible keyframes, then the best `second_neighbours` of
  // each of those, in that order, each once, kf and bad keyframes left out.
  std::vector<map::KeyFrame*> Targets(map::KeyFrame* kf) const;

  // Where point p is searched for in a keyframe at T_c_w (centre O, undistorted image bounds b): none when
  // z <= 0, the projection u = (fx x/z + cx, fy y/z + cy) is outside [min, max) of b, the distance d = |p - O|
  // is outside [0.8 min_distance, 1.2 max_distance], or (p - O) . normal < 0.5 d. Otherwise the candidate at u
  // with the predicted level l (ScalePyramid::PredictLevel) and radius 3 s^l.
  std::optional<matching::FuseCandidate> Project(const map::MapPoint& p, const SE3d& T_c_w,
                                                 const Eigen::Vector3d& centre, const ImageBounds& b) const;

  // ORB-SLAM's Fuse of `points` into `target`: every good point not yet observed by target with a candidate
  // (Project) is searched for (matching::Matcher::FuseSearch); a match with keypoint k merges the point with
  // target's point at k when k has a good one (map::Map::Merge), and adds the observation otherwise. Points are
  // taken in order; one made bad or observed by target by an earlier merge is skipped. Returns the number fused.
  int Fuse(map::KeyFrame* target, const std::vector<map::MapPoint*>& points, map::Map* map);

  // kf's points into each target, then the targets' good points (each once, in target order) into kf; then
  // kf's good points refreshed and kf's connections updated. Returns the number fused.
  int FuseWithNeighbours(map::KeyFrame* kf, PointRefresher* refresher, map::Map* map);

 private:
  Camera camera_;
  frontend::ScalePyramid pyramid_;
  matching::Matcher matcher_;
  int neighbours_, second_neighbours_;
  // Scratch, reused across keyframes.
  std::vector<matching::FuseCandidate> candidates_;
  std::vector<map::MapPoint*> candidate_points_;
  std::vector<int> best_;
};

}  // namespace attslam::mapping
