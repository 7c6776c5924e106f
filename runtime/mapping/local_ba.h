// The bundle adjustments of local mapping, built once: a window of keyframes and points, the one problem builder
// both the initial two-view BA and the local BA use, the one schedule (kernels::ba::RunLocalBundleAdjustment,
// which bench/ba times) and the write-back to the map.
//
// ORB-SLAM's Optimizer::LocalBundleAdjustment graph: the new keyframe and its covisible keyframes are optimised,
// the other keyframes that observe their points are fixed, and every observation is a reprojection edge with the
// information of its keypoint's octave, 1 / sigma^2(level). Each edge also carries KeyFrameData::weights of its
// keypoint: 1 in the ORB-SLAM baseline, the saliency weight in Attention-SLAM (the seam where saliency reaches
// the optimiser).
#pragma once

#include <atomic>
#include <cstddef>
#include <utility>
#include <vector>

#include "kernels/ba/bundle_adjuster.h"
#include "kernels/ba/problem.h"
#include "kernels/common/status.h"
#include "runtime/core/camera.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/map_types.h"

namespace attslam::mapping {

// The keyframes and points of one bundle adjustment, in problem order: camera c is keyframes[c], point j is
// points[j]. keyframes[0 .. num_free) are the window, optimised unless fixed_forever (the map's gauge); the rest
// only observe window points and stay fixed.
struct BaWindow {
  std::vector<map::KeyFrame*> keyframes;
  std::size_t num_free = 0;
  std::vector<map::MapPoint*> points;

  // At least one keyframe to optimise and one point: otherwise there is no BA to run.
  bool HasWork() const;
};

// The local window of kf: kf, then its covisible keyframes in kf->ordered (descending weight), skipping bad
// ones; the good points of those keyframes, each once, keyframe by keyframe in keypoint order; then every other
// good keyframe observing one of these points, in the order the points and their observations are met.
BaWindow LocalWindow(map::KeyFrame* kf);

// The whole map of a two-view initialisation: kf1 (the gauge) and kf2 both in the window, every good point of
// the map in storage order.
BaWindow InitialWindow(const map::Map& map, map::KeyFrame* kf1, map::KeyFrame* kf2);

// Observation o of a built problem is point links[o].first seen by keyframe links[o].second.
using ObservationLinks = std::vector<std::pair<map::MapPoint*, map::KeyFrame*>>;

// The one problem builder. A pinhole camera (K of `camera`, the undistorted pixels' model) per window keyframe,
// fixed when c >= num_free or fixed_forever; a free point per window point at its p_w; per point, in its
// observation order, one observation per keyframe of the window that sees it: uv = the keypoint's undistorted
// position, information = pyramid.inv_sigma2[level], weight = KeyFrameData::weights[keypoint].
void BuildBaProblem(const BaWindow& window, const Camera& camera, const frontend::ScalePyramid& pyramid,
                    kernels::ba::Problem* problem, ObservationLinks* links);

// Writes a solved problem back: the poses of the free keyframes, every point's position; then each observation
// marked outlier is erased (map::Map::EraseObservation), and a point left with fewer than 2 observations is
// erased from *map. Point geometry is not refreshed (the caller knows when it is due).
void WriteBack(const kernels::ba::Problem& problem, const BaWindow& window, const ObservationLinks& links,
               map::Map* map);

// Build, solve, write back, with the problem and the solver's buffers kept from one BA to the next (one per
// mapping thread).
class WindowBundleAdjuster {
 public:
  WindowBundleAdjuster(const Camera& camera, const frontend::ScalePyramid& pyramid);

  void Build(const BaWindow& window);
  // The schedule on the built problem; interrupt may be null (never interrupted).
  Result<kernels::ba::LocalBaSummary> Solve(const kernels::ba::LocalBaOptions& options,
                                            const std::atomic<bool>* interrupt);
  void WriteBack(const BaWindow& window, map::Map* map) const { mapping::WriteBack(problem_, window, links_, map); }

  // The problem as the optimiser received it (after Build) or left it (after Solve).
  const kernels::ba::Problem& problem() const { return problem_; }

 private:
  Camera camera_;
  frontend::ScalePyramid pyramid_;
  kernels::ba::BundleAdjuster adjuster_;
  kernels::ba::Problem problem_;
  ObservationLinks links_;
};

}  // namespace attslam::mapping
