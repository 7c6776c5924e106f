// Tracker: monocular two-view initialisation (ORB-SLAM's MonocularInitialization), see tracker.h.
#include "runtime/tracking/tracker.h"

#include "runtime/core/stopwatch.h"

namespace attslam::tracking {

void Tracker::Initialize(FrameResult* result) {
  const SteadyClock::time_point tm = SteadyClock::now();
  const int n = static_cast<int>(current_.features.size());
  if (!init_started_) {
    if (n > options_.init_min_features) {
      init_frame_.index = current_.index;
      init_frame_.stamp = current_.stamp;
      init_frame_.features = current_.features;
      init_prev_matched_ = current_.features.undistorted;
      init_started_ = true;
    }
    result->timings.matching_ms = MsSince(tm);
    return;
  }
  if (n <= options_.init_min_features) {
    init_started_ = false;
    return;
  }
  const int matches = matcher_.SearchForInitialization(init_frame_.features, current_.features, &init_prev_matched_,
                                                       options_.init_search_window, 0.9, &init_matches_);
  result->timings.matching_ms = MsSince(tm);
  if (matches < options_.init_min_matches) {
    init_started_ = false;
    return;
  }
  two_view_matches_.clear();
  for (std::size_t i = 0; i < init_matches_.size(); ++i) {
    if (init_matches_[i] >= 0) two_view_matches_.push_back({static_cast<int>(i), init_matches_[i]});
  }
  const SteadyClock::time_point tg = SteadyClock::now();
  Result<geometry::TwoViewResult> two_view =
      geometry::InitializeTwoView(options_.two_view, camera_.K(), init_frame_.features.undistorted,
                                  current_.features.undistorted, two_view_matches_);
  result->timings.pose_ms += MsSince(tg);
  // An error here means inconsistent inputs, which Track() does not produce; treat it as a failed attempt.
  if (!two_view.ok() || two_view->model == geometry::TwoViewModel::kNone) return;

  map::InitialMapMessage message;
  message.map_id = map_id_;
  message.kf1 = MakeKeyFrameData(init_frame_);
  std::shared_ptr<map::KeyFrameData> kf2 = MakeKeyFrameData(current_);
  const map::KeyFrameId kf2_id = kf2->id;
  message.kf2 = std::move(kf2);
  message.T_c2_w = two_view->T_c2_c1;
  for (std::size_t m = 0; m < two_view_matches_.size(); ++m) {
    if (!two_view->triangulated[m]) continue;
    message.points_w.push_back(two_view->points_c1[m]);
    message.keypoints.emplace_back(two_view_matches_[m].i1, two_view_matches_[m].i2);
  }
  const SteadyClock::time_point ts = SteadyClock::now();
  link_->Send(std::move(message));
  link_->WaitUntilProcessed();
  result->timings.mapping_ms += MsSince(ts);
  TakeNewSnapshot();
  const int slot = snapshot_ && snapshot_->map_id == map_id_ ? snapshot_->KeyFrameSlot(kf2_id) : -1;
  init_started_ = false;
  if (slot < 0) return;  // mapping found too few points after the initial BA and dropped the map

  const map::SnapshotKeyFrame& kf = snapshot_->keyframes[slot];
  current_.T_c_w = kf.T_c_w;
  current_.point_slot = kf.point_slot;
  current_.outlier.assign(current_.point_slot.size(), 0);
  current_.StoreIds(*snapshot_);
  reference_kf_ = kf.id;
  last_keyframe_frame_ = current_.index;
  state_ = TrackingState::kOk;
  has_velocity_ = false;
  result->initialized_here = true;
  result->tracked = true;
  result->keyframe = true;
  result->method = "init";
  result->T_c_w = current_.T_c_w;
  result->reference_kf = kf.id;
  result->matches = current_.NumMatches();
}

}  // namespace attslam::tracking
