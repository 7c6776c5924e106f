// Tracking: one frame in, its pose out. ORB-SLAM's Tracking for a monocular camera, reading the map only through
// the LocalMapSnapshot that mapping publishes, and reaching mapping only through messages (mapping_client.h).
//
// Tracker is the composition of these parts, each with its own tests (tests/tracking):
//   tracking_state.h        the state machine: not initialised / ok / lost, which searches a frame tries, the
//                           recovery and reset rules
//   two_view_initializer.h  the reference frame, its matches, the two-view solve and the InitialMapMessage
//   motion_model.h          constant velocity: update, prediction, invalidation
//   snapshot_matcher.h      the searches against the last frame and the reference keyframe, and the matching step
//                           of the local-map search
//   local_map.h             local keyframes, frustum/scale/viewing-angle checks, visible/found counters
//   pose_refinement.h       weighted pose-only optimisation after each search, outliers dropped
//   keyframe_decision.h     ORB-SLAM's keyframe rules; keyframe_insertion.h: reference keyframe and the message
//   mapping_client.h        messages down, replies and snapshots back, the BA interrupt flag
//
// Per frame (Track):
//   1. ORB features, undistorted and gridded (frontend/frame_features.h); per-keypoint weights (1: the seam).
//   2. The newest snapshot, if mapping published one; the last frame's matches move to it by point id.
//   3. By state:
//      not initialised  two-view initialisation; on success the two keyframes and points go to mapping, and
//                       tracking waits for mapping's answer, the first snapshot of the new map. With an init
//                       worker (StartInitWorker, the two-thread pipeline) the attempts run on the worker's thread
//                       and nothing waits: the frame is handed over, a map the worker made is sent to mapping,
//                       and the first frame after mapping's answer is tracked against the new map from keyframe
//                       2's pose (init_worker.h).
//      ok / lost        the state's searches in order until one gives a pose (each refined), then the local
//                       map (refined again). Tracked: the motion model is updated. Not tracked: lost, and after
//                       the reset rule the map is given up and initialisation starts over on a new map.
//   4. The pose entropy of the frame (entropy_criterion.h), the keyframe decision (ORB-SLAM's rules, then the
//      entropy criterion when on) and, if positive, a NewKeyFrameMessage; when mapping is busy, a BA interrupt.
// Nothing here blocks on mapping except, without an init worker, the one wait for the snapshot of a freshly
// initialised map.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/ba/pose_optimizer.h"
#include "kernels/common/status.h"
#include "runtime/core/camera.h"
#include "runtime/core/lie.h"
#include "runtime/core/options.h"
#include "runtime/core/trace.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/geometry/two_view.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/map/messages.h"
#include "runtime/matching/matcher.h"
#include "runtime/saliency/keypoint_weights.h"
#include "runtime/tracking/entropy_criterion.h"
#include "runtime/tracking/init_worker.h"
#include "runtime/tracking/keyframe_decision.h"
#include "runtime/tracking/keyframe_insertion.h"
#include "runtime/tracking/local_map.h"
#include "runtime/tracking/mapping_client.h"
#include "runtime/tracking/motion_model.h"
#include "runtime/tracking/pose_refinement.h"
#include "runtime/tracking/snapshot_matcher.h"
#include "runtime/tracking/tracked_frame.h"
#include "runtime/tracking/tracking_state.h"
#include "runtime/tracking/two_view_initializer.h"

namespace attslam::tracking {

struct TrackerOptions {
  OrbOptions orb;
  int init_feature_factor = 5;  // features extracted while initialising, x orb.features (ORB-SLAM3: 5, ORB-SLAM2: 2)
  int init_min_features = 100;  // ORB-SLAM: more than 100 keypoints in both frames ...
  int init_min_matches = 100;   // ... and at least 100 matches
  double init_search_window = 100.0;
  double init_min_motion_deg = 0.25;  // no two-view solve while the camera stands still (two_view_initializer.h)
  geometry::TwoViewOptions two_view;
  double motion_search_radius = 15.0;  // px at level 0 (ORB-SLAM mono: 15, doubled on a second attempt)
  int motion_min_matches = 20;
  double reference_search_radius = 60.0;  // the bag-of-words stand-in
  double lost_search_radius = 120.0;
  int reference_min_matches = 15;
  int min_inliers_after_pose = 10;
  int local_map_min_inliers = 30;  // 50 in the frames right after a recovery
  int lost_frames_before_reset = 40;
  kernels::ba::PoseOptimizerOptions pose;
  KeyFrameDecisionOptions keyframes;
  EntropyKeyFrameOptions entropy;   // Attention-SLAM's entropy-ratio criterion; off: ORB-SLAM's rules alone
  saliency::WeightOptions weights;  // w = (p + b) / 255 when the frame comes with a saliency map
  Status Validate() const;
};

// The saliency map a frame's keypoint weights are read from (saliency/keypoint_weights.h): the frame's own map, or
// the newest one available, `age_frames` frames older. Without one every weight is 1 (the ORB-SLAM baseline).
struct FrameSaliency {
  const cv::Mat* map = nullptr;  // CV_8UC1 of the image's size
  int age_frames = 0;
};

struct FrameTimings {
  double saliency_ms = 0;  // the frame's saliency map, when computed before tracking (synchronous mode)
  double orb_ms = 0;
  double matching_ms = 0;  // every search: initialisation, motion model, reference keyframe, local map
  double pose_ms = 0;      // pose-only optimisation, every call
  double keyframe_ms = 0;  // the decision and building the keyframe message
  double mapping_ms = 0;   // handing a message to mapping: the whole mapping step in the synchronous mode, a
                           // queue push with two threads, plus the wait for the first snapshot of a new map
  double total_ms = 0;     // the whole Track call
};

struct FrameResult {
  std::int64_t index = 0;
  TimestampNs stamp = 0;
  TrackingState state = TrackingState::kNotInitialized;
  bool tracked = false;  // state ok after this frame: T_c_w is an estimate
  SE3d T_c_w;
  int map_id = 0;
  bool keyframe = false;
  bool keyframe_refused_standing_still = false;  // ORB-SLAM's rules wanted one, the camera had not moved
  bool initialized_here = false;  // this frame completed initialisation
  // A two-view solve made a map on this frame (sent to mapping; initialized_here tells whether mapping kept it).
  std::optional<InitSolve> init_solve;
  std::optional<InitAttempt> init_attempt;  // the initialiser's step on a frame tracked while not initialised
  bool recovered_here = false;    // tracking came back from lost on this frame without a reset
  bool reset_here = false;        // the map was given up on this frame
  int saliency_age = -1;          // frames between this frame and the map its weights came from; -1: no map
  int matches = 0;                // inlier matches after the last pose optimisation
  int local_map_points = 0;
  int map_keyframes = 0;  // whole-map totals of the snapshot a tracked frame used (statistics only)
  int map_points = 0;
  const char* method = "";  // "init", "motion", "reference", "recovery", ""
  // The pose relative to a keyframe, so the final trajectory can follow the keyframe as mapping refines it
  // (ORB-SLAM's trajectory output): the newest keyframe of the snapshot the frame was tracked in, or the frame
  // itself when it became one; reference_kf is kNoId when no keyframe was at hand.
  map::KeyFrameId reference_kf = map::kNoId;
  SE3d T_c_r;
  // The pose entropy of the frame's last pose-only solve (entropy_criterion.h), computed in every mode; empty for
  // frames not tracked. The initialising frame (keyframe 2) has H from a pose-only solve against the initial map
  // made for this purpose (its pose stays the initial BA's), and no alpha.
  FrameEntropy entropy;
  EntropyEffect entropy_effect = EntropyEffect::kNone;  // what the criterion did to ORB-SLAM's verdict
  FrameTimings timings;
};

class Tracker {
 public:
  // port: tracking's end of the link to mapping; ba_interrupt: the pipeline's BA interrupt flag, or null (the
  // synchronous pipeline has nothing to interrupt). Both outlive the tracker.
  static Result<std::unique_ptr<Tracker>> Create(const TrackerOptions& options, const Camera& camera, MappingPort* port,
                                                 pipeline::InterruptFlag* ba_interrupt);
  ~Tracker();

  // Tracks one frame. Errors only for bad input (image size or type); a frame that cannot be tracked is a
  // FrameResult with tracked = false.
  // `saliency` (may be null: every weight 1) gives the keypoint weights of this frame's pose optimisations and, if
  // it becomes a keyframe, of every BA that observes it. A map of the wrong size or type is an input error.
  Result<FrameResult> Track(const cv::Mat& image, std::int64_t index, TimestampNs stamp,
                            const FrameSaliency* saliency = nullptr);

  // Runs two-view initialisation on a thread of its own (init_worker.h), pinned to `core` if given, each attempt
  // a slice on `track` if not null. Before the first Track; once.
  Status StartInitWorker(std::optional<int> core, trace::Track* track);
  // With the init worker: each attempt it made, with the frame it was made on, in order (frames.csv shows them
  // on their frames' rows).
  struct FrameInitAttempt {
    std::int64_t frame_index = -1;
    InitAttempt attempt;
  };
  const std::vector<FrameInitAttempt>& worker_init_attempts() const { return worker_attempts_; }
  // End of stream: the init worker's attempt in flight, if any, finishes and joins worker_init_attempts() (a map it
  // made is not sent). No Track after it.
  void DrainInitWorker();

  TrackingState state() const { return state_.state(); }
  // The frame two-view initialisation is matching against (its keyframe 1 if it succeeds), while it has one;
  // never with the init worker (which owns the initialiser while it works).
  std::optional<std::int64_t> init_reference() const {
    if (init_worker_) return std::nullopt;
    return initializer_.has_reference() ? std::optional<std::int64_t>(initializer_.reference_index()) : std::nullopt;
  }
  int resets() const { return state_.resets(); }
  const frontend::ScalePyramid& pyramid() const { return extractor_->pyramid(); }
  // Records every stage of Track as a slice on `track` (core/trace.h), null: off. The caller's thread must be the
  // track's only writer while Track runs.
  void set_trace(trace::Track* track) { trace_ = track; }

 private:
  Tracker(const TrackerOptions& options, const Camera& camera, MappingPort* port, pipeline::InterruptFlag* ba_interrupt,
          std::unique_ptr<frontend::FeatureExtractor> extractor,
          std::unique_ptr<frontend::FeatureExtractor> init_extractor);

  void TakeNewSnapshot();
  void Initialize(FrameResult* result);
  void InitializeWithWorker(FrameResult* result);
  // With the worker: the frame after mapping answered the initial map; false when mapping dropped the map.
  bool StartOnInitialMap(FrameResult* result);
  bool TrackPose(FrameResult* result);  // the state's searches, then the local map
  bool RunSearch(PoseSearch search, FrameResult* result);
  bool TrackWithMotionModel(FrameResult* result);
  bool TrackReferenceKeyFrame(double radius, FrameResult* result);
  bool TrackLocalMap(FrameResult* result);
  int RefinePose(FrameResult* result);  // returns inliers, drops outlier matches
  void Tracked(FrameResult* result);
  void Lost(FrameResult* result);
  void MaybeInsertKeyFrame(FrameResult* result);
  void Reset(FrameResult* result);
  int ReferenceKeyFrameSlot() const { return keyframes_.ReferenceSlot(local_map_.snapshot(), state_.map_id()); }

  TrackerOptions options_;
  std::unique_ptr<frontend::FeatureExtractor> extractor_;
  // More features while initialising (init_feature_factor), so that enough level-0 matches exist.
  std::unique_ptr<frontend::FeatureExtractor> init_extractor_;
  MappingClient mapping_;
  TrackingStateMachine state_;
  TwoViewInitializer initializer_;
  MotionModel motion_;
  SnapshotMatcher matcher_;
  LocalMap local_map_;
  PoseRefiner refiner_;
  KeyFrameInserter keyframes_;
  KeyFrameIds keyframe_ids_;
  TrackedFrame current_, last_;
  // The last frame can anchor the next: it was tracked (or initialised) and no reset came since. It keeps its
  // pose while tracking is lost (recovery starts from it), but not its matches.
  bool last_valid_ = false;
  trace::Track* trace_ = nullptr;
  // With the init worker: a map it made was sent to mapping, whose answer has not been taken yet.
  bool awaiting_map_ = false;
  InitSolve pending_solve_;
  map::KeyFrameId pending_kf2_ = map::kNoId;
  std::vector<FrameInitAttempt> worker_attempts_;
  // Last: stopped and destroyed first, before the initialiser and the ids it works on.
  std::unique_ptr<InitWorker> init_worker_;
};

}  // namespace attslam::tracking
