// Local mapping: the only writer of the map. ORB-SLAM's LocalMapping for a monocular camera, fed by tracking's
// messages (map/messages.h) and answering with LocalMapSnapshots. LocalMapper is the composition; each step is
// a part of its own, with its own tests (tests/mapping):
//
// Per keyframe (ORB-SLAM's order):
//   1. insert (keyframe_insertion.h): observations of the points tracking matched, their normals, scale ranges
//      and descriptors, and the keyframe's covisibility edges;
//   2. cull recent points (recent_points.h): found in < 25 % of the frames that should have seen them, or still
//      seen by at most 2 keyframes two keyframes after their creation;
//   3. triangulate (triangulation.h) with the 20 best covisible keyframes (epipolar search, parallax, depth,
//      reprojection chi^2 and scale-consistency checks);
//   4. when no other keyframe waits: fuse duplicates with the neighbours, 20 + their best 5 (fusion.h); weighted
//      local BA over the covisible window with the keyframes outside it fixed (local_ba.h: weights =
//      KeyFrameData::weights, the saliency seam; the schedule is kernels::ba::RunLocalBundleAdjustment, which
//      tracking can interrupt between its stages); then cull keyframes more than 90 % of whose points are seen
//      by at least 3 other keyframes at the same, a finer or the next coarser octave (keyframe_culling.h);
//   5. publish a snapshot of the local map.
// Initial maps get a full BA (the same problem builder and schedule, 20 iterations in one stage) and their median
// depth scaled to 1 first.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "kernels/ba/bundle_adjuster.h"
#include "kernels/common/isa.h"
#include "runtime/core/camera.h"
#include "runtime/core/trace.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/map/map_types.h"
#include "runtime/map/messages.h"
#include "runtime/mapping/final_poses.h"
#include "runtime/mapping/fusion.h"
#include "runtime/mapping/local_ba.h"
#include "runtime/mapping/point_refresh.h"
#include "runtime/mapping/recent_points.h"
#include "runtime/mapping/triangulation.h"
#include "runtime/pipeline/interrupt_flag.h"

namespace attslam::mapping {

struct LocalMapperOptions {
  int triangulation_neighbours = 20;  // ORB-SLAM monocular
  // Ratio test of the epipolar search for new points (matching::Matcher::SearchForTriangulation; 1: off, as in
  // ORB-SLAM, whose vocabulary narrows the candidates instead). Repeated textures need it: see triangulation.h.
  double triangulation_ratio = 0.8;
  // The least baseline / median depth of a keyframe pair that triangulates new points. ORB-SLAM's 0.01 lets
  // keyframes a frame or two apart triangulate: at 1 % of the depth a 1 px error moves a point by ~20 % of its
  // depth and a twin match in a repeated texture anywhere; 3 % keeps such pairs out (measured on the shared
  // renderer's MH_01, three seeds: scale drift 1.03 to 1.06 against 1.03 to 1.5 with 0.01).
  double triangulation_min_baseline = 0.03;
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

// A keyframe of any map at the end of the run, with its final pose (a culled one's solved again against the final
// map, mapping/final_poses.h).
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
  LocalMapper(const LocalMapper&) = delete;
  LocalMapper& operator=(const LocalMapper&) = delete;

  // Handles one message; `more_pending` says another keyframe is already queued (fusion, BA and culling then
  // wait for it, as in ORB-SLAM).
  void Process(map::MappingMessage message, bool more_pending);

  const MappingStats& stats() const { return stats_; }
  // Records each message and its steps (insertion, point culling, triangulation, fusion, local BA, keyframe
  // culling, the snapshot) as slices on `track` (core/trace.h), null: off. The thread running Process must be the
  // track's only writer (the tracking thread's track in the synchronous mode).
  void set_trace(trace::Track* track) { trace_ = track; }
  // Every keyframe of every map, culled ones flagged (call after the stage has stopped).
  std::vector<KeyFrameRecord> KeyFrames() const;
  int map_points() const { return map_ ? map_->NumGoodPoints() : 0; }
  // The problem of the last bundle adjustment, initial or local, as the optimiser left it: the observations'
  // weights and information as it received them, its solution before the write-back (for an initial map, before
  // the scaling to median depth 1), its outlier flags. Read-only: what tests check the optimiser received.
  const kernels::ba::Problem& last_ba_problem() const { return bundle_adjuster_.problem(); }

 private:
  void OnInitialMap(const map::InitialMapMessage& message);
  void OnNewKeyFrame(const map::NewKeyFrameMessage& message, bool more_pending);
  void StartMap(int map_id);
  void LocalBundleAdjustment(map::KeyFrame* kf, std::int64_t frame);
  void Publish(const map::KeyFrame* newest);
  void PublishEmpty(int map_id);

  LocalMapperOptions options_;
  PublishFn publish_;
  pipeline::InterruptFlag* ba_interrupt_;  // the pipeline's; may be null

  // The parts, each with its scratch.
  PointRefresher refresher_;
  PointTriangulator triangulator_;
  PointFuser fuser_;
  WindowBundleAdjuster bundle_adjuster_;
  RecentPoints recent_points_;
  FinalPoseSolver final_poses_;

  std::unique_ptr<map::Map> map_;
  // The keyframes of the maps given up by a reset, with their final poses, for the output. The maps themselves
  // are freed: kept whole, each reset's map stayed in memory to the end (about 24 MB per map of the built-in flight,
  // so RSS grew by that much with every reset of a looped run).
  std::vector<KeyFrameRecord> finished_keyframes_;
  std::uint64_t version_ = 0;
  MappingStats stats_;
  trace::Track* trace_ = nullptr;
};

}  // namespace attslam::mapping
