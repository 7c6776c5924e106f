// Tracking: one frame in, its pose out. ORB-SLAM's Tracking for a monocular camera, reading the map only through
// the LocalMapSnapshot that mapping publishes.
//
// Per frame (Track):
//   1. ORB features, undistorted and gridded (frontend/frame_features.h).
//   2. The newest snapshot, if mapping published one; the last frame's matches move to it by point id.
//   3. By state:
//      not initialised  two-view initialisation against a reference frame (geometry/two_view.h); on success
//                       the two keyframes and points go to mapping, which answers with the first snapshot.
//      ok               motion model (constant velocity, projection search of the last frame's points), else
//                       the reference keyframe (projection search around the last pose with a wide window: the
//                       bag-of-words search of ORB-SLAM arrives with place recognition); then the local map
//                       (points of the keyframes covisible with the current matches, projection search with
//                       viewing-angle and scale checks); weighted pose-only optimisation after each search.
//      lost             the reference-keyframe search with a wider window, from the last good pose; after
//                       `lost_frames_before_reset` frames without success (or on a map of at most 5 keyframes)
//                       the map is given up and initialisation starts over on a new map.
//   4. The keyframe decision (keyframe_decision.h) and, if positive, a NewKeyFrameMessage.
// Nothing here blocks on mapping except the one wait for the snapshot of a freshly initialised map.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/ba/pose_optimizer.h"
#include "kernels/common/status.h"
#include "runtime/core/camera.h"
#include "runtime/core/lie.h"
#include "runtime/core/options.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/geometry/two_view.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/map/messages.h"
#include "runtime/matching/matcher.h"
#include "runtime/tracking/keyframe_decision.h"

namespace attslam::tracking {

enum class TrackingState { kNotInitialized, kOk, kLost };
std::string_view TrackingStateName(TrackingState state);

// How tracking reaches mapping. The synchronous system runs mapping inside Send; the threaded one queues.
class MappingLink {
 public:
  virtual ~MappingLink() = default;
  virtual void Send(map::MappingMessage message) = 0;
  // Replaces *current with the newest published snapshot when there is a newer one; true if it did.
  virtual bool TakeSnapshot(std::shared_ptr<const map::LocalMapSnapshot>* current) = 0;
  // Mapping is idle and accepts a keyframe now (ORB-SLAM's AcceptKeyFrames).
  virtual bool AcceptsKeyFrames() const = 0;
  // Asks a running local BA to stop early, because tracking wants to insert a keyframe.
  virtual void InterruptBundleAdjustment() = 0;
  // Blocks until mapping has handled every message sent so far, and published its answer (initialisation only).
  virtual void WaitUntilProcessed() = 0;
};

struct TrackerOptions {
  OrbOptions orb;
  int init_feature_factor = 5;  // features extracted while initialising, x orb.features (ORB-SLAM3: 5, ORB-SLAM2: 2)
  int init_min_features = 100;  // ORB-SLAM: more than 100 keypoints in both frames ...
  int init_min_matches = 100;   // ... and at least 100 matches
  double init_search_window = 100.0;
  geometry::TwoViewOptions two_view;
  double motion_search_radius = 15.0;     // px at level 0 (ORB-SLAM mono: 15, doubled on a second attempt)
  int motion_min_matches = 20;
  double reference_search_radius = 60.0;  // the bag-of-words stand-in
  double lost_search_radius = 120.0;
  int reference_min_matches = 15;
  int min_inliers_after_pose = 10;
  int local_map_min_inliers = 30;        // 50 in the frames right after a recovery
  int lost_frames_before_reset = 40;
  kernels::ba::PoseOptimizerOptions pose;
  KeyFrameDecisionOptions keyframes;
  Status Validate() const;
};

struct FrameTimings {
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
  bool initialized_here = false;  // this frame completed initialisation
  bool recovered_here = false;    // tracking came back from lost on this frame without a reset
  bool reset_here = false;        // the map was given up on this frame
  int matches = 0;                // inlier matches after the last pose optimisation
  int local_map_points = 0;
  const char* method = "";        // "init", "motion", "reference", "recovery", ""
  // The pose relative to the reference keyframe, so the final trajectory can follow the keyframe as mapping
  // refines it (ORB-SLAM's trajectory output); reference_kf is kNoId when the keyframe was not at hand.
  map::KeyFrameId reference_kf = map::kNoId;
  SE3d T_c_r;
  FrameTimings timings;
};

class Tracker {
 public:
  static Result<std::unique_ptr<Tracker>> Create(const TrackerOptions& options, const Camera& camera,
                                                 MappingLink* link);
  ~Tracker();

  // Tracks one frame. Errors only for bad input (image size or type); a frame that cannot be tracked is a
  // FrameResult with tracked = false.
  Result<FrameResult> Track(const cv::Mat& image, std::int64_t index, TimestampNs stamp);

  TrackingState state() const { return state_; }
  int resets() const { return resets_; }
  const frontend::ScalePyramid& pyramid() const { return extractor_->pyramid(); }

 private:
  struct Frame {
    std::int64_t index = 0;
    TimestampNs stamp = 0;
    frontend::FrameFeatures features;
    std::vector<int> point_slot;  // per keypoint: slot in snapshot_, or -1
    std::vector<map::PointId> point_id;  // per keypoint: the id behind point_slot (set once the frame is tracked)
    std::vector<std::uint8_t> outlier;
    SE3d T_c_w;
    void ClearMatches();
    void StoreIds(const map::LocalMapSnapshot& snapshot);
    int NumMatches() const;
  };

  Tracker(const TrackerOptions& options, const Camera& camera, MappingLink* link,
          std::unique_ptr<frontend::FeatureExtractor> extractor,
          std::unique_ptr<frontend::FeatureExtractor> init_extractor);

  void TakeNewSnapshot();
  void Initialize(FrameResult* result);
  bool TrackWithMotionModel(FrameResult* result);
  bool TrackReferenceKeyFrame(double radius, FrameResult* result);
  bool TrackLocalMap(FrameResult* result);
  int OptimizePose(FrameResult* result);  // returns inliers, drops outlier matches
  void MaybeInsertKeyFrame(FrameResult* result);
  void Reset(FrameResult* result);
  void ProjectReferenceKeyFrame(const map::SnapshotKeyFrame& kf, const SE3d& T_c_w, double radius);
  int ReferenceKeyFrameSlot() const;
  // p_c = T_c_w p_w and its undistorted pixel; false behind the camera or outside the undistorted bounds.
  bool Project(const Eigen::Vector3d& p_w, const SE3d& T_c_w, Eigen::Vector3d* p_c, Eigen::Vector2d* uv) const;
  // Moves the matches of the last search (keypoint_to_ref_) into current_.point_slot; returns how many.
  int ApplyMatches();
  std::shared_ptr<map::KeyFrameData> MakeKeyFrameData(const Frame& frame);

  // keypoint_to_ref_ marker of keypoints matched by an earlier search (any value other than kNoMatch).
  static constexpr int kMatchedBefore = -2;

  TrackerOptions options_;
  Camera camera_;
  MappingLink* link_;
  std::unique_ptr<frontend::FeatureExtractor> extractor_;
  // More features while initialising (init_feature_factor), so that enough level-0 matches exist.
  std::unique_ptr<frontend::FeatureExtractor> init_extractor_;
  matching::Matcher matcher_;
  KeyFrameDecision keyframe_decision_;

  TrackingState state_ = TrackingState::kNotInitialized;
  std::shared_ptr<const map::LocalMapSnapshot> snapshot_;
  int map_id_ = 0;
  Frame current_, last_;
  bool last_valid_ = false;
  SE3d velocity_;  // T_c_w(current) * T_c_w(last)^-1
  bool has_velocity_ = false;
  map::KeyFrameId reference_kf_ = map::kNoId;
  map::KeyFrameId next_keyframe_id_ = 0;
  std::int64_t last_keyframe_frame_ = -1;
  std::int64_t last_recovery_frame_ = -1000000;
  int lost_frames_ = 0;
  int resets_ = 0;
  kernels::ba::PoseOptimizerResult last_pose_result_;

  // Initialisation.
  bool init_started_ = false;
  Frame init_frame_;
  std::vector<Eigen::Vector2d> init_prev_matched_;
  std::vector<int> init_matches_;
  std::vector<geometry::TwoViewMatch> two_view_matches_;

  // Per-snapshot-point counters since the last keyframe (sized to the snapshot) and per-frame scratch.
  std::vector<int> visible_, found_;
  std::vector<std::uint32_t> point_mark_;  // frame stamp per snapshot point: already in the local map
  std::vector<int> keyframe_votes_;        // per snapshot keyframe
  std::uint32_t mark_ = 0;
  std::vector<matching::ProjectedFeature> refs_;
  std::vector<int> ref_slot_;       // snapshot point slot of refs_[r]
  std::vector<int> keypoint_to_ref_;
  std::vector<kernels::ba::PoseObservation> pose_observations_;
  std::vector<int> pose_keypoints_;  // keypoint of pose_observations_[o]
  std::vector<int> local_keyframes_;
};

}  // namespace attslam::tracking
