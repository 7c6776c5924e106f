// Monocular two-view initialisation (ORB-SLAM's Tracking::MonocularInitialization): a reference frame, then the
// frames after it matched against it until a two-view reconstruction (geometry/two_view.h) succeeds, which
// becomes the InitialMapMessage of a new map.
//
// Per frame (Add), with n the frame's keypoints:
//   no reference yet   the frame becomes the reference if n > min_features;
//   n <= min_features  the reference is dropped;
//   otherwise          level-0 matches to the reference (Matcher::SearchForInitialization within `search_window`
//                      px of where each reference keypoint was last matched, ratio 0.9); fewer than min_matches
//                      drop the reference; else the two-view solve on the matches: on success the message below
//                      (and the reference is dropped: the next attempt, if mapping rejects the map, starts over),
//                      on failure the reference stays for the next frame.
// The message: keyframe 1 = the reference (the world frame, T_c1_w = identity), keyframe 2 = the frame, with ids
// first_id and first_id + 1; T_c2_w = the solve's T_c2_c1; per triangulated match its point in camera-1 = world
// coordinates and its keypoints (i1 in the reference, i2 in the frame), in match order (reference keypoint order).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "kernels/orb/hamming.h"
#include "runtime/geometry/two_view.h"
#include "runtime/map/messages.h"
#include "runtime/matching/matcher.h"
#include "runtime/tracking/tracked_frame.h"

namespace attslam::tracking {

struct TwoViewInitializerOptions {
  int min_features = 100;  // ORB-SLAM: more than 100 keypoints in both frames ...
  int min_matches = 100;   // ... and at least 100 matches
  double search_window = 100.0;
  double ratio = 0.9;
  // The two-view solve is skipped while no more than geometry::kTwoViewParallaxRank matches (50) have moved this
  // angle (between their bearing rays, rotation included) since the reference: a camera standing still. Such a
  // solve fails anyway: the reconstruction's parallax is its 51st-largest point parallax, which must reach
  // two_view.min_parallax_deg (1 deg), and a match's parallax cannot much exceed its ray's motion (a quarter of
  // it here, for margin). It cost 7 to 20 ms a frame on the tracking thread, for nothing, through every
  // stand-still before initialisation (issue 17's tail). 0: always solve (ORB-SLAM).
  double min_motion_deg = 0.25;
  geometry::TwoViewOptions two_view;
};

// What one Add did, and the time it spent (the message is only filled for kMapMade).
// kNoMotion: matched, but too little motion since the reference to try a solve (min_motion_deg).
// The last three are not Add's but the tracker's, when the initialiser runs on its own thread (init_worker.h):
// kSubmitted, the frame was handed to the worker (frames.csv shows the worker's step in its place);
// kWorkerBusy, the worker was still on an earlier frame, so this one is not attempted; kAwaitingMap, a map was
// made and mapping's answer (the initial BA) has not come yet.
enum class InitStep {
  kReferenceSet,
  kNoReference,
  kRestarted,
  kNoMotion,
  kSolveFailed,
  kMapMade,
  kSubmitted,
  kWorkerBusy,
  kAwaitingMap
};
// "reference_set", "no_reference", "restarted", "no_motion", "solve_failed", "map_made", "submitted",
// "worker_busy", "awaiting_map"
const char* InitStepName(InitStep step);

// One Add as frames.csv tabulates it while initialising: what it did, against which reference, with how many
// matches, and the two-view solve's figures when one ran (kSolveFailed, kMapMade).
struct InitAttempt {
  InitStep step = InitStep::kNoReference;
  std::int64_t reference_index = -1;  // -1: no reference
  int matches = 0;                    // level-0 matches to the reference (0 when none were searched)
  bool solved = false;                // a two-view solve ran: parallax_deg and h_ratio are set
  double parallax_deg = 0;            // of the chosen model's best hypothesis (two_view.h)
  double h_ratio = 0;                 // S_H / (S_H + S_F); H is chosen above 0.50
  geometry::TwoViewFailure failure = geometry::TwoViewFailure::kNone;  // why the solve failed (kSolveFailed)
};
struct InitTimings {
  double matching_ms = 0;
  double solve_ms = 0;
};

// The two-view solve that made a map (kMapMade), for stats.json: what it was made from.
struct InitSolve {
  std::int64_t reference_index = -1;  // the reference frame (keyframe 1)
  std::int64_t frame_index = -1;      // the frame solved against it (keyframe 2)
  geometry::TwoViewModel model = geometry::TwoViewModel::kNone;
  double h_ratio = 0;       // S_H / (S_H + S_F)
  double parallax_deg = 0;  // the reconstruction's (two_view.h)
  int matches = 0;          // level-0 matches to the reference
  int triangulated = 0;
  double depth_spread = 0;  // of the triangulated points: 90th / 10th percentile of their depth in camera 1
};

class TwoViewInitializer {
 public:
  TwoViewInitializer(const TwoViewInitializerOptions& options, const Eigen::Matrix3d& K,
                     kernels::orb::HammingKernels hamming);

  // Feeds one frame of map `map_id` (see above). On kMapMade *message is the new map and ids has given two ids.
  InitStep Add(const TrackedFrame& frame, int map_id, KeyFrameIds* ids, map::InitialMapMessage* message,
               InitTimings* timings);
  // The solve of the last kMapMade.
  const InitSolve& last_solve() const { return last_solve_; }
  // The last Add.
  const InitAttempt& last_attempt() const { return last_attempt_; }
  // Drops the reference (a reset).
  void Restart() { has_reference_ = false; }
  // Mapping dropped the map of the last kMapMade (too few points after its initial BA): the reference of that
  // solve is taken back, so the next attempts match against it again. The camera keeps moving away from it, so
  // they see more parallax than a fresh reference would. The init worker uses it (ORB-SLAM, and the inline path,
  // start over from the next frame): with its sparser attempts a fresh reference after a dropped map made a
  // second marginal map, of ~1 deg parallax, that tracking lost within frames on a hand-held start.
  void RestoreReference() { has_reference_ = last_solve_.reference_index == reference_.index; }
  bool has_reference() const { return has_reference_; }
  std::int64_t reference_index() const { return reference_.index; }

 private:
  // Whether more than kTwoViewParallaxRank of two_view_matches_ moved at least min_motion_deg between the
  // reference and `frame`.
  bool MovedEnough(const TrackedFrame& frame) const;

  TwoViewInitializerOptions options_;
  Eigen::Matrix3d K_;
  matching::Matcher matcher_;
  bool has_reference_ = false;
  TrackedFrame reference_;                   // index, stamp, features, weights
  std::vector<Eigen::Vector2d> prev_matched_;  // per reference keypoint: where it was last matched
  std::vector<int> matches_;                   // per reference keypoint: its keypoint in the frame, or -1
  std::vector<geometry::TwoViewMatch> two_view_matches_;
  std::vector<double> depths_;
  InitSolve last_solve_;
  InitAttempt last_attempt_;
};

}  // namespace attslam::tracking
