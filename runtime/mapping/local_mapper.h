// Local mapping: the only writer of the map. ORB-SLAM's LocalMapping for a monocular camera, fed by tracking's
// messages (map/messages.h) and answering with LocalMapSnapshots.
//
// Per keyframe (ORB-SLAM's order):
//   1. insert: observations of the points tracking matched, their normals, scale ranges and descriptors, and the
//      keyframe's covisibility edges;
//   2. cull recent points: found in < 25 % of the frames that should have seen them, or still seen by at most 2
//      keyframes two keyframes after their creation;
//   3. triangulate with the 20 best covisible keyframes (epipolar search, parallax, depth, reprojection chi^2 and
//      scale-consistency checks);
//   4. when no other keyframe waits: fuse duplicates with the neighbours (20 + their best 5), weighted local BA
//      over the covisible window with the keyframes outside it fixed (weights = KeyFrameData::weights, the
//      saliency seam), then cull keyframes whose points are 90 % seen by at least 3 other keyframes at the same or
//      a finer scale;
//   5. publish a snapshot of the local map.
// Initial maps get a full BA (20 iterations) and their median depth scaled to 1 first.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "kernels/ba/bundle_adjuster.h"
#include "runtime/core/camera.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/map/map_types.h"
#include "runtime/map/messages.h"
#include "runtime/matching/matcher.h"
#include "runtime/pipeline/interrupt_flag.h"

namespace attslam::mapping {

struct LocalMapperOptions {
  int triangulation_neighbours = 20;  // ORB-SLAM monocular
  int fusion_neighbours = 20;
  int fusion_second_neighbours = 5;
  double redundancy_ratio = 0.9;
  bool cull_keyframes = true;
  int initial_ba_iterations = 20;
  int initial_min_points = 100;  // ORB-SLAM resets when fewer points survive the initial BA
  kernels::ba::LocalBaOptions local_ba;
  map::SnapshotOptions snapshot;
  Status Validate() const;
};

struct MappingStats {
  int keyframes_inserted = 0;
  int keyframes_culled = 0;
  int points_created = 0;
  int points_culled = 0;
  int points_fused = 0;
  int local_ba_runs = 0;
  int local_ba_interrupted = 0;
  int initial_maps = 0;
  int failed_initial_maps = 0;
  double total_ms = 0;  // time spent processing messages
  double ba_ms = 0;
};

// A keyframe of any map at the end of the run, with its final pose.
struct KeyFrameRecord {
  int map_id = 0;
  map::KeyFrameId id = map::kNoId;
  std::int64_t frame_index = 0;
  TimestampNs stamp = 0;
  SE3d T_c_w;
  bool culled = false;
};

using PublishFn = std::function<void(std::shared_ptr<const map::LocalMapSnapshot>)>;

class LocalMapper {
 public:
  // ba_interrupt: the pipeline's flag through which tracking asks a running local BA to stop between its two
  // stages; null when nothing can interrupt (the synchronous mode).
  LocalMapper(const LocalMapperOptions& options, const Camera& camera, const frontend::ScalePyramid& pyramid,
              kernels::Isa isa, PublishFn publish, pipeline::InterruptFlag* ba_interrupt);
  ~LocalMapper();

  // Handles one message; `more_pending` says another keyframe is already queued (fusion, BA and culling then
  // wait for it, as in ORB-SLAM).
  void Process(map::MappingMessage message, bool more_pending);

  const MappingStats& stats() const { return stats_; }
  // Every keyframe of every map, culled ones flagged (call after the stage has stopped).
  std::vector<KeyFrameRecord> KeyFrames() const;
  int map_points() const { return map_ ? map_->NumGoodPoints() : 0; }

 private:
  void CreateInitialMap(map::InitialMapMessage& message);
  void InsertKeyFrame(map::NewKeyFrameMessage& message, bool more_pending);
  void StartMap(int map_id);
  map::KeyFrame* ProcessNewKeyFrame(map::NewKeyFrameMessage& message);
  void CullRecentPoints(const map::KeyFrame* kf);
  void CreateNewPoints(map::KeyFrame* kf);
  void FuseWithNeighbours(map::KeyFrame* kf);
  int Fuse(map::KeyFrame* target, const std::vector<map::MapPoint*>& points);
  void LocalBundleAdjustment(map::KeyFrame* kf);
  void CullKeyFrames(map::KeyFrame* kf);
  void UpdateDescriptor(map::MapPoint* point);
  double MedianDepth(const map::KeyFrame* kf) const;
  void Publish(const map::KeyFrame* newest);
  void PublishEmpty(int map_id);

  LocalMapperOptions options_;
  Camera camera_;
  Eigen::Matrix3d K_, K_inv_;
  frontend::ScalePyramid pyramid_;
  matching::Matcher matcher_;
  kernels::ba::BundleAdjuster bundle_adjuster_;
  PublishFn publish_;
  pipeline::InterruptFlag* ba_interrupt_;  // the pipeline's; may be null

  std::unique_ptr<map::Map> map_;
  std::vector<std::unique_ptr<map::Map>> finished_maps_;  // maps given up by a reset, kept for the output
  std::vector<map::MapPoint*> recent_points_;
  std::uint64_t version_ = 0;
  MappingStats stats_;

  // Scratch, reused across keyframes.
  std::vector<const std::uint8_t*> descriptor_rows_;
  std::vector<int> descriptor_scratch_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<std::uint8_t> use1_, use2_;
  std::vector<matching::FuseCandidate> fuse_candidates_;
  std::vector<map::MapPoint*> fuse_points_;
  std::vector<int> fuse_best_;
  kernels::ba::Problem problem_;
};

}  // namespace attslam::mapping
