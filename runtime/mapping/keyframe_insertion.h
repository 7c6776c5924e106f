// Keyframe insertion, ORB-SLAM's ProcessNewKeyFrame (and the insertion half of CreateInitialMapMonocular): what
// tracking sent becomes keyframes, observations and covisibility edges of the map.
#pragma once

#include <vector>

#include "runtime/map/map_types.h"
#include "runtime/map/messages.h"
#include "runtime/mapping/point_refresh.h"

namespace attslam::mapping {

// Adds message.data at message.T_c_w to *map, then
//   1. adds tracking's counts to every good point it names: visible += v.visible, found += v.found (recent-point
//      culling reads found / visible);
//   2. for each keypoint i matched to a good point p (message.point_ids[i]) that kf does not observe yet: the
//      observation (p, kf, i), and p's descriptor and geometry refreshed;
//   3. the keyframe's covisibility edges (map::Map::UpdateConnections, which also updates the neighbours').
// Ids the map does not hold, and bad points, are skipped: tracking's snapshot may be older than a culling.
map::KeyFrame* InsertKeyFrame(const map::NewKeyFrameMessage& message, PointRefresher* refresher, map::Map* map);

struct InitialKeyFrames {
  map::KeyFrame* kf1 = nullptr;  // the world frame and the map's gauge (fixed_forever: the first keyframe)
  map::KeyFrame* kf2 = nullptr;
};

// The two keyframes of an initial map (kf1 at the identity, kf2 at message.T_c2_w) into an empty *map, and one
// point per triangulated point, in message order, observed by both at message.keypoints[i], with its descriptor
// and geometry; then both keyframes' covisibility edges.
InitialKeyFrames InsertInitialMap(const map::InitialMapMessage& message, PointRefresher* refresher, map::Map* map);

// The monocular scale is arbitrary; ORB-SLAM fixes it by making kf1's median depth 1: kf2's translation and every
// good point of `points` are multiplied by 1 / median_depth (median_depth > 0). Geometry is not refreshed.
void ScaleInitialMap(double median_depth, map::KeyFrame* kf2, const std::vector<map::MapPoint*>& points);

}  // namespace attslam::mapping
