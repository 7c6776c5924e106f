// The typed messages between tracking and mapping (pipeline/stage_port.h). Tracking never touches the Map:
// everything mapping needs to add to it travels down in a MappingMessage; what tracking needs back comes as a
// LocalMapSnapshot and, after every message mapping has handled, a MappingReply.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "runtime/core/lie.h"
#include "runtime/map/map_types.h"

namespace attslam::map {

// A new map from two-view initialisation: keyframes 1 (the world frame, T_c1_w = identity) and 2, and the
// triangulated points in the world (= camera 1) frame with their keypoints in both. Mapping runs the initial
// full BA, scales the median depth of keyframe 1 to 1, and publishes the first snapshot of map `map_id` (or an
// empty snapshot of that map with `initialisation_failed` when too few points survive).
struct InitialMapMessage {
  int map_id = 0;
  std::shared_ptr<const KeyFrameData> kf1, kf2;
  SE3d T_c2_w;
  std::vector<Eigen::Vector3d> points_w;
  std::vector<std::pair<int, int>> keypoints;  // per point: (keypoint in kf1, keypoint in kf2)
};

// Tracking's per-point counts since its last keyframe: frames whose frustum held the point, and frames that
// matched it. Mapping adds them to the point (recent-point culling uses found / visible).
struct PointVisibility {
  PointId id = kNoId;
  int visible = 0;
  int found = 0;
};

struct NewKeyFrameMessage {
  int map_id = 0;
  std::shared_ptr<const KeyFrameData> data;
  SE3d T_c_w;
  std::vector<PointId> point_ids;  // per keypoint: the map point it was matched to (inliers only), or kNoId
  std::vector<PointVisibility> visibility;
};

// Tracking gave up on map `old_map_id`: mapping drops it and starts map `new_map_id` empty.
struct ResetMessage {
  int new_map_id = 0;
};

struct EndOfStreamMessage {};

using MappingMessage = std::variant<InitialMapMessage, NewKeyFrameMessage, ResetMessage, EndOfStreamMessage>;

// Mapping -> tracking, one after every MappingMessage mapping has handled (the pipeline's runner sends it, after
// any snapshot that message produced has been published): how many messages mapping has handled in all. Mapping
// is idle, and accepts a keyframe (ORB-SLAM's AcceptKeyFrames), when tracking has a reply to every message it sent.
struct MappingReply {
  std::uint64_t processed = 0;
};

}  // namespace attslam::map
