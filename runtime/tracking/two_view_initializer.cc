#include "runtime/tracking/two_view_initializer.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "runtime/core/stopwatch.h"

namespace attslam::tracking {

const char* InitStepName(InitStep step) {
  switch (step) {
    case InitStep::kReferenceSet:
      return "reference_set";
    case InitStep::kNoReference:
      return "no_reference";
    case InitStep::kRestarted:
      return "restarted";
    case InitStep::kNoMotion:
      return "no_motion";
    case InitStep::kSolveFailed:
      return "solve_failed";
    case InitStep::kMapMade:
      return "map_made";
    case InitStep::kSubmitted:
      return "submitted";
    case InitStep::kWorkerBusy:
      return "worker_busy";
    case InitStep::kAwaitingMap:
      return "awaiting_map";
  }
  return "?";
}

TwoViewInitializer::TwoViewInitializer(const TwoViewInitializerOptions& options, const Eigen::Matrix3d& K,
                                       kernels::orb::HammingKernels hamming)
    : options_(options), K_(K), matcher_(hamming) {}

bool TwoViewInitializer::MovedEnough(const TrackedFrame& frame) const {
  // Rays through the undistorted pixels, K^-1 x~; the angle between a match's two rays is its image motion.
  const double fx = K_(0, 0), fy = K_(1, 1), cx = K_(0, 2), cy = K_(1, 2);
  const auto ray = [&](const Eigen::Vector2d& x) { return Eigen::Vector3d((x.x() - cx) / fx, (x.y() - cy) / fy, 1.0); };
  const double min_rad = options_.min_motion_deg * std::numbers::pi / 180.0;
  std::size_t moved = 0;
  for (const geometry::TwoViewMatch& m : two_view_matches_) {
    const Eigen::Vector3d r1 = ray(reference_.features.undistorted[static_cast<std::size_t>(m.i1)]);
    const Eigen::Vector3d r2 = ray(frame.features.undistorted[static_cast<std::size_t>(m.i2)]);
    if (std::atan2(r1.cross(r2).norm(), r1.dot(r2)) >= min_rad && ++moved > geometry::kTwoViewParallaxRank) {
      return true;
    }
  }
  return false;
}

InitStep TwoViewInitializer::Add(const TrackedFrame& frame, int map_id, KeyFrameIds* ids,
                                 map::InitialMapMessage* message, InitTimings* timings) {
  const SteadyClock::time_point tm = SteadyClock::now();
  const int n = static_cast<int>(frame.features.size());
  last_attempt_ = InitAttempt{};
  if (!has_reference_) {
    if (n <= options_.min_features) {
      timings->matching_ms = MsSince(tm);
      return InitStep::kNoReference;
    }
    reference_.index = frame.index;
    reference_.stamp = frame.stamp;
    reference_.features = frame.features;
    reference_.weights = frame.weights;
    prev_matched_ = frame.features.undistorted;
    has_reference_ = true;
    timings->matching_ms = MsSince(tm);
    last_attempt_ = {InitStep::kReferenceSet, frame.index};
    return InitStep::kReferenceSet;
  }
  last_attempt_.reference_index = reference_.index;
  if (n <= options_.min_features) {
    has_reference_ = false;
    last_attempt_.step = InitStep::kRestarted;
    return InitStep::kRestarted;
  }
  const int matches = matcher_.SearchForInitialization(reference_.features, frame.features, &prev_matched_,
                                                       options_.search_window, options_.ratio, &matches_);
  timings->matching_ms = MsSince(tm);
  last_attempt_.matches = matches;
  if (matches < options_.min_matches) {
    has_reference_ = false;
    last_attempt_.step = InitStep::kRestarted;
    return InitStep::kRestarted;
  }
  two_view_matches_.clear();
  for (std::size_t i = 0; i < matches_.size(); ++i) {
    if (matches_[i] >= 0) two_view_matches_.push_back({static_cast<int>(i), matches_[i]});
  }
  if (options_.min_motion_deg > 0 && !MovedEnough(frame)) {
    last_attempt_.step = InitStep::kNoMotion;  // the reference stays: the camera may move next frame
    return InitStep::kNoMotion;
  }
  const SteadyClock::time_point tg = SteadyClock::now();
  Result<geometry::TwoViewResult> two_view = geometry::InitializeTwoView(
      options_.two_view, K_, reference_.features.undistorted, frame.features.undistorted, two_view_matches_);
  timings->solve_ms += MsSince(tg);
  // An error here means inconsistent inputs, which tracking does not produce; treat it as a failed attempt.
  last_attempt_.step = InitStep::kSolveFailed;
  if (!two_view.ok()) return InitStep::kSolveFailed;
  const double scores = two_view->score_h + two_view->score_f;
  last_attempt_.solved = true;
  last_attempt_.parallax_deg = two_view->parallax_deg;
  last_attempt_.h_ratio = scores > 0 ? two_view->score_h / scores : 0;
  last_attempt_.failure = two_view->failure;
  if (two_view->model == geometry::TwoViewModel::kNone) return InitStep::kSolveFailed;
  last_attempt_.step = InitStep::kMapMade;

  last_solve_.reference_index = reference_.index;
  last_solve_.frame_index = frame.index;
  last_solve_.model = two_view->model;
  last_solve_.h_ratio = last_attempt_.h_ratio;
  last_solve_.parallax_deg = two_view->parallax_deg;
  last_solve_.matches = matches;
  last_solve_.triangulated = two_view->num_triangulated;
  depths_.clear();
  for (std::size_t m = 0; m < two_view_matches_.size(); ++m) {
    if (two_view->triangulated[m]) depths_.push_back(two_view->points_c1[m].z());
  }
  last_solve_.depth_spread = 0;
  if (depths_.size() >= 2) {
    std::sort(depths_.begin(), depths_.end());
    const double lo = depths_[depths_.size() / 10], hi = depths_[depths_.size() * 9 / 10];
    last_solve_.depth_spread = lo > 0 ? hi / lo : 0;
  }
  message->map_id = map_id;
  message->kf1 = MakeKeyFrameData(reference_, ids->Next());
  message->kf2 = MakeKeyFrameData(frame, ids->Next());
  message->T_c2_w = two_view->T_c2_c1;
  message->points_w.clear();
  message->keypoints.clear();
  for (std::size_t m = 0; m < two_view_matches_.size(); ++m) {
    if (!two_view->triangulated[m]) continue;
    message->points_w.push_back(two_view->points_c1[m]);
    message->keypoints.emplace_back(two_view_matches_[m].i1, two_view_matches_[m].i2);
  }
  has_reference_ = false;
  return InitStep::kMapMade;
}

}  // namespace attslam::tracking
