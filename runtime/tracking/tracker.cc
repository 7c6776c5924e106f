#include "runtime/tracking/tracker.h"

#include <algorithm>
#include <limits>
#include <string>
#include <utility>

#include "runtime/core/stopwatch.h"

namespace attslam::tracking {

Status TrackerOptions::Validate() const {
  ATTSLAM_RETURN_IF_ERROR(orb.Validate());
  ATTSLAM_RETURN_IF_ERROR(two_view.Validate());
  ATTSLAM_RETURN_IF_ERROR(pose.Validate());
  ATTSLAM_RETURN_IF_ERROR(keyframes.Validate());
  ATTSLAM_RETURN_IF_ERROR(entropy.Validate());
  ATTSLAM_RETURN_IF_ERROR(weights.Validate());
  if (!(init_min_motion_deg >= 0.0 && init_min_motion_deg < 10.0)) {
    return Status::InvalidArgument("init_min_motion_deg: expected 0 to 10 degrees, got " +
                                   std::to_string(init_min_motion_deg));
  }
  if (init_feature_factor < 1 || init_feature_factor > 10) {
    return Status::InvalidArgument("tracking.init_feature_factor: expected 1..10, got " +
                                   std::to_string(init_feature_factor));
  }
  if (init_min_features < 8 || init_min_matches < 8) {
    return Status::InvalidArgument("tracking.init_min_features / init_min_matches: expected >= 8");
  }
  if (!(motion_search_radius > 0 && reference_search_radius > 0 && lost_search_radius > 0 && init_search_window > 0)) {
    return Status::InvalidArgument("tracking search radii: expected > 0");
  }
  if (lost_frames_before_reset < 1) return Status::InvalidArgument("tracking.lost_frames_before_reset: expected >= 1");
  return Status::Ok();
}

namespace {

TwoViewInitializerOptions InitializerOptions(const TrackerOptions& options) {
  TwoViewInitializerOptions o;
  o.min_features = options.init_min_features;
  o.min_matches = options.init_min_matches;
  o.search_window = options.init_search_window;
  o.min_motion_deg = options.init_min_motion_deg;
  o.two_view = options.two_view;
  return o;
}

}  // namespace

Result<std::unique_ptr<Tracker>> Tracker::Create(const TrackerOptions& options, const Camera& camera, MappingPort* port,
                                                 pipeline::InterruptFlag* ba_interrupt) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  ATTSLAM_CHECK(port != nullptr);
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<frontend::FeatureExtractor> extractor,
                           frontend::FeatureExtractor::Create(options.orb, camera));
  OrbOptions init_orb = options.orb;
  init_orb.features *= options.init_feature_factor;
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<frontend::FeatureExtractor> init_extractor,
                           frontend::FeatureExtractor::Create(init_orb, camera));
  // Warm-up: each extractor's first image sizes its pyramid and keypoint buffers (and OpenCV its own state), about
  // 10 ms that would otherwise fall on the first frame and on the first frame after initialisation (the tail).
  // A fixed noise image, so that the buffers reach the sizes of a textured frame; the extractors keep no state
  // from one image to the next, so the frames' results do not change.
  cv::Mat noise(camera.height(), camera.width(), CV_8UC1);
  cv::RNG rng(0x5eed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  frontend::FrameFeatures discard;
  ATTSLAM_RETURN_IF_ERROR(extractor->Extract(noise, &discard));
  ATTSLAM_RETURN_IF_ERROR(init_extractor->Extract(noise, &discard));
  return std::unique_ptr<Tracker>(
      new Tracker(options, camera, port, ba_interrupt, std::move(extractor), std::move(init_extractor)));
}

Tracker::Tracker(const TrackerOptions& options, const Camera& camera, MappingPort* port,
                 pipeline::InterruptFlag* ba_interrupt, std::unique_ptr<frontend::FeatureExtractor> extractor,
                 std::unique_ptr<frontend::FeatureExtractor> init_extractor)
    : options_(options),
      extractor_(std::move(extractor)),
      init_extractor_(std::move(init_extractor)),
      mapping_(port, ba_interrupt),
      state_(options.lost_frames_before_reset),
      initializer_(InitializerOptions(options), camera.K(), kernels::orb::SelectHammingKernels(extractor_->isa())),
      matcher_(kernels::orb::SelectHammingKernels(extractor_->isa()),
               FrameProjector::Make(camera, extractor_->bounds())),
      refiner_(options.pose, camera),
      keyframes_(options.keyframes, options.entropy) {}

Tracker::~Tracker() = default;

Result<FrameResult> Tracker::Track(const cv::Mat& image, std::int64_t index, TimestampNs stamp,
                                   const FrameSaliency* saliency) {
  const SteadyClock::time_point t0 = SteadyClock::now();
  FrameResult result;
  result.index = index;
  result.stamp = stamp;
  current_.index = index;
  current_.stamp = stamp;
  frontend::FeatureExtractor& extractor =
      state_.state() == TrackingState::kNotInitialized ? *init_extractor_ : *extractor_;
  ATTSLAM_RETURN_IF_ERROR(extractor.Extract(image, &current_.features));
  if (trace_ != nullptr) {
    const kernels::orb::OrbStageTimings& ot = extractor.last_timings();
    trace_->Slice("orb", t0, SteadyClock::now(), index,
                  {{"keypoints", static_cast<double>(current_.features.size())},
                   {"pyramid_ms", ot.pyramid_ms},
                   {"fast_ms", ot.fast_ms},
                   {"distribute_ms", ot.distribute_ms},
                   {"orient_ms", ot.orient_ms},
                   {"describe_ms", ot.describe_ms}});
  }
  current_.ClearMatches();
  if (saliency != nullptr && saliency->map != nullptr) {
    if (saliency->map->size() != image.size()) {
      return Status::InvalidArgument("saliency map of frame " + std::to_string(index) + ": " +
                                     std::to_string(saliency->map->cols) + "x" + std::to_string(saliency->map->rows) +
                                     ", expected the image's " + std::to_string(image.cols) + "x" +
                                     std::to_string(image.rows));
    }
    ATTSLAM_RETURN_IF_ERROR(
        saliency::KeypointWeights(*saliency->map, current_.features.keypoints, options_.weights, &current_.weights));
    result.saliency_age = saliency->age_frames;
  } else {
    current_.weights.assign(current_.features.size(), 1.0f);  // the ORB-SLAM baseline
  }
  result.timings.orb_ms = MsSince(t0);

  TakeNewSnapshot();

  if (state_.state() == TrackingState::kNotInitialized) {
    Initialize(&result);
  } else if (TrackPose(&result)) {
    Tracked(&result);
  } else {
    Lost(&result);
  }
  if (result.tracked) {  // an initialised frame is tracked, except one the worker's map could not place
    std::swap(last_, current_);
    last_valid_ = true;
  } else if (state_.state() != TrackingState::kLost) {
    last_valid_ = false;
  }
  result.state = state_.state();
  result.map_id = state_.map_id();
  trace::EndStage(trace_, "track", index, t0, &result.timings.total_ms);
  if (trace_ != nullptr && result.tracked) {
    // Messages mapping has not replied to yet, as of the last reply tracking took (the keyframe decision takes
    // them every tracked frame): mapping's queue as tracking sees it.
    trace_->Counter("mapping_backlog", static_cast<double>(mapping_.sent() - mapping_.processed()), SteadyClock::now());
  }
  return result;
}

void Tracker::TakeNewSnapshot() {
  if (!local_map_.Refresh(
          [this](std::shared_ptr<const map::LocalMapSnapshot>* s) { return mapping_.TakeSnapshot(s); })) {
    return;
  }
  // The last frame's matches refer to the previous snapshot's slots: carry them over by point id.
  if (!last_valid_ || local_map_.snapshot()->map_id != state_.map_id()) return;
  last_.CarryMatches(*local_map_.snapshot());
}

Status Tracker::StartInitWorker(std::optional<int> core, trace::Track* track) {
  ATTSLAM_CHECK(!init_worker_);
  worker_attempts_.reserve(4096);  // a few minutes of frames at 20 Hz before growing
  init_worker_ = std::make_unique<InitWorker>(&initializer_, &keyframe_ids_);
  return init_worker_->Start(core, track);
}

void Tracker::DrainInitWorker() {
  if (!init_worker_) return;
  if (const InitOutcome* outcome = init_worker_->AwaitTake()) {
    worker_attempts_.push_back({outcome->frame_index, outcome->attempt});
  }
}

void Tracker::Initialize(FrameResult* result) {
  if (init_worker_) {
    InitializeWithWorker(result);
    return;
  }
  map::InitialMapMessage message;
  InitTimings timings;
  const SteadyClock::time_point ti = SteadyClock::now();
  const InitStep step = initializer_.Add(current_, state_.map_id(), &keyframe_ids_, &message, &timings);
  if (trace_ != nullptr) {
    // The initialiser times its matching and its two-view solve; the slice shows the whole step, its args the split.
    trace_->Slice("initialise", ti, SteadyClock::now(), current_.index,
                  {{"matching_ms", timings.matching_ms},
                   {"two_view_ms", timings.solve_ms},
                   {"map_made", step == InitStep::kMapMade ? 1.0 : 0.0}});
  }
  result->init_attempt = initializer_.last_attempt();
  result->timings.matching_ms = timings.matching_ms;
  result->timings.pose_ms += timings.solve_ms;
  if (step != InitStep::kMapMade) return;
  result->init_solve = initializer_.last_solve();

  const map::KeyFrameId kf2_id = message.kf2->id;
  const SteadyClock::time_point ts = SteadyClock::now();
  mapping_.Send(std::move(message));
  mapping_.AwaitSent();
  trace::EndStage(trace_, "initial_map.wait", current_.index, ts, &result->timings.mapping_ms);
  TakeNewSnapshot();
  const map::LocalMapSnapshot* snapshot = local_map_.snapshot();
  const int slot = snapshot && snapshot->map_id == state_.map_id() ? snapshot->KeyFrameSlot(kf2_id) : -1;
  if (slot < 0) return;  // mapping found too few points after the initial BA and dropped the map

  const map::SnapshotKeyFrame& kf = snapshot->keyframes[slot];
  keyframes_.KeyFrameMade(current_.index, kf.id, kf.T_c_w);
  // Keyframe 2's covariance, for the keyframe entropies (the uncertainty of xi_1:2): a pose-only solve against
  // the initial map, as every later keyframe has. Its pose and outlier classification are dropped (the frame
  // keeps the initial BA's), so tracking proceeds as without it. Keyframe 1, the map's origin, has none.
  current_.T_c_w = kf.T_c_w;
  current_.point_slot = kf.point_slot;
  const SteadyClock::time_point tp = SteadyClock::now();
  refiner_.Refine(*snapshot, init_extractor_->pyramid(), current_.weights, &current_);
  trace::EndStage(trace_, "pose", current_.index, tp, &result->timings.pose_ms);
  result->entropy = keyframes_.ObserveEntropy(current_.index, refiner_.last_result());
  current_.T_c_w = kf.T_c_w;
  current_.point_slot = kf.point_slot;
  current_.outlier.assign(current_.point_slot.size(), 0);
  current_.StoreIds(*snapshot);
  state_.OnInitialized();
  motion_.Invalidate();
  result->initialized_here = true;
  result->tracked = true;
  result->keyframe = true;
  result->method = "init";
  result->T_c_w = current_.T_c_w;
  result->reference_kf = kf.id;
  result->matches = current_.NumMatches();
}

void Tracker::InitializeWithWorker(FrameResult* result) {
  const SteadyClock::time_point ti = SteadyClock::now();
  InitAttempt& attempt = result->init_attempt.emplace();
  const auto end = [&] {
    if (trace_ != nullptr) {
      trace_->Slice("initialise", ti, SteadyClock::now(), current_.index,
                    {{"step", static_cast<double>(static_cast<int>(attempt.step))}});
    }
    result->timings.matching_ms += MsSince(ti);
  };
  if (awaiting_map_) {
    // AcceptsKeyFrames: every message sent has been answered, the initial map's included (mapping publishes the
    // snapshot of a kept map before it answers).
    if (!mapping_.AcceptsKeyFrames()) {
      attempt.step = InitStep::kAwaitingMap;
      end();
      return;
    }
    awaiting_map_ = false;
    TakeNewSnapshot();
    result->init_solve = pending_solve_;
    if (StartOnInitialMap(result)) {
      // Tracked (or lost) against the new map like any frame, with that step's own slices and times; this slice
      // only marks where initialisation ended. The frame has no init step of its own.
      if (trace_ != nullptr) trace_->Slice("initialise", ti, SteadyClock::now(), current_.index, {{"map_made", 1.0}});
      result->init_attempt.reset();
      return;
    }
    // Mapping dropped the map (too few points after the initial BA): the worker is idle, so the initialiser is
    // tracking's to give its reference back.
    initializer_.RestoreReference();
  }
  if (InitOutcome* outcome = init_worker_->Take()) {
    worker_attempts_.push_back({outcome->frame_index, outcome->attempt});
    if (outcome->attempt.step == InitStep::kMapMade) {
      pending_solve_ = outcome->solve;
      pending_kf2_ = outcome->message.kf2->id;
      mapping_.Send(std::move(outcome->message));
      awaiting_map_ = true;
      attempt.step = InitStep::kAwaitingMap;
      end();
      return;
    }
  }
  if (init_worker_->idle()) {
    init_worker_->Submit(current_, state_.map_id());
    attempt.step = InitStep::kSubmitted;
  } else {
    attempt.step = InitStep::kWorkerBusy;
  }
  end();
}

bool Tracker::StartOnInitialMap(FrameResult* result) {
  const map::LocalMapSnapshot* snapshot = local_map_.snapshot();
  const int slot = snapshot && snapshot->map_id == state_.map_id() ? snapshot->KeyFrameSlot(pending_kf2_) : -1;
  if (slot < 0) return false;
  const map::SnapshotKeyFrame& kf = snapshot->keyframes[slot];
  keyframes_.KeyFrameMade(pending_solve_.frame_index, kf.id, kf.T_c_w);
  state_.OnInitialized();
  motion_.Invalidate();
  result->initialized_here = true;
  // This frame comes a few frames after keyframe 2 (the worker's attempt and mapping's initial BA took them): it is
  // tracked against the new map from keyframe 2's pose, with a recovery's wide window. Keyframe 2 itself has no
  // pose entropy then (no pose-only solve of its own frame).
  last_.T_c_w = kf.T_c_w;
  last_valid_ = false;
  if (TrackReferenceKeyFrame(options_.lost_search_radius, result) && TrackLocalMap(result)) {
    Tracked(result);
    // The next frame predicts its pose from the motion since keyframe 2, spread over the frames between, rather
    // than searching keyframe 2's points again from this pose: keyframe 2 lies several frames back, and on the
    // built-in hand-held start that search found 28 to 35 matches, too few to keep a young map.
    motion_.UpdateOver(current_.T_c_w, kf.T_c_w, static_cast<int>(current_.index - pending_solve_.frame_index));
    result->method = "init";
  } else {
    Lost(result);
  }
  return true;
}

bool Tracker::TrackPose(FrameResult* result) {
  bool ok = false;
  for (const PoseSearch search : state_.Searches(motion_.valid())) {
    ok = RunSearch(search, result);
    if (ok) {
      result->method = PoseSearchName(search);
      break;
    }
  }
  return ok && TrackLocalMap(result);
}

bool Tracker::RunSearch(PoseSearch search, FrameResult* result) {
  switch (search) {
    case PoseSearch::kMotionModel:
      return TrackWithMotionModel(result);
    case PoseSearch::kReferenceKeyFrame:
      return TrackReferenceKeyFrame(options_.reference_search_radius, result);
    case PoseSearch::kRecovery:
      return TrackReferenceKeyFrame(options_.lost_search_radius, result);
  }
  return false;
}

bool Tracker::TrackWithMotionModel(FrameResult* result) {
  const map::LocalMapSnapshot* snapshot = local_map_.snapshot();
  if (!last_valid_ || snapshot == nullptr) return false;
  const SteadyClock::time_point tm = SteadyClock::now();
  current_.T_c_w = motion_.Predict(last_.T_c_w);
  const int matches = matcher_.MatchLastFrame(last_, *snapshot, extractor_->pyramid(), options_.motion_search_radius,
                                              options_.motion_min_matches, &current_);
  trace::EndStage(trace_, "match.motion_model", current_.index, tm, &result->timings.matching_ms,
                  {{"matches", static_cast<double>(matches)}});
  if (matches < options_.motion_min_matches) return false;
  return RefinePose(result) >= options_.min_inliers_after_pose;
}

bool Tracker::TrackReferenceKeyFrame(double radius, FrameResult* result) {
  const int slot = ReferenceKeyFrameSlot();
  if (slot < 0) return false;
  const SteadyClock::time_point tm = SteadyClock::now();
  // Without a motion model the best guess is the last pose; the window is wide enough for the motion a
  // failed motion model implies.
  current_.T_c_w = last_.T_c_w;
  const map::LocalMapSnapshot& snapshot = *local_map_.snapshot();
  const int matches = matcher_.MatchKeyFrame(snapshot.keyframes[slot], snapshot, radius, &current_);
  trace::EndStage(trace_, "match.reference_keyframe", current_.index, tm, &result->timings.matching_ms,
                  {{"matches", static_cast<double>(matches)}, {"radius_px", radius}});
  if (matches < options_.reference_min_matches) return false;
  return RefinePose(result) >= options_.min_inliers_after_pose;
}

int Tracker::RefinePose(FrameResult* result) {
  const SteadyClock::time_point tp = SteadyClock::now();
  const int inliers = refiner_.Refine(*local_map_.snapshot(), extractor_->pyramid(), current_.weights, &current_);
  trace::EndStage(trace_, "pose", current_.index, tp, &result->timings.pose_ms,
                  {{"inliers", static_cast<double>(inliers)}});
  result->matches = inliers;
  return inliers;
}

bool Tracker::TrackLocalMap(FrameResult* result) {
  const SteadyClock::time_point tm = SteadyClock::now();
  const int best = local_map_.SelectKeyFrames(current_);
  if (best < 0) {
    trace::EndStage(trace_, "match.local_map", current_.index, tm, &result->timings.matching_ms);
    return false;
  }
  keyframes_.set_reference(local_map_.snapshot()->keyframes[best].id);
  const bool after_recovery = current_.index < state_.last_recovery_frame() + 2;
  result->local_map_points =
      local_map_.ProjectPoints(current_, matcher_.projector(), extractor_->pyramid(), after_recovery);
  matcher_.MatchMore(local_map_.refs(), local_map_.ref_slots(), &current_);
  trace::EndStage(trace_, "match.local_map", current_.index, tm, &result->timings.matching_ms,
                  {{"projected", static_cast<double>(result->local_map_points)}});

  const int inliers = RefinePose(result);
  local_map_.CountFound(current_);
  // ORB-SLAM asks for 50 inliers in the frames right after a recovery, 30 otherwise.
  const int needed = current_.index < state_.last_recovery_frame() + options_.keyframes.max_frames
                         ? std::max(50, options_.local_map_min_inliers)
                         : options_.local_map_min_inliers;
  return inliers >= needed;
}

void Tracker::Tracked(FrameResult* result) {
  if (state_.OnTracked(current_.index)) result->recovered_here = true;
  if (last_valid_) motion_.Update(current_.T_c_w, last_.T_c_w);
  result->tracked = true;
  result->T_c_w = current_.T_c_w;
  const map::LocalMapSnapshot& snapshot = *local_map_.snapshot();
  current_.StoreIds(snapshot);
  result->map_keyframes = snapshot.map_keyframes;
  result->map_points = snapshot.map_points;
  // The trajectory's anchor: the newest keyframe mapping has processed, rather than the one sharing the most
  // points (ORB-SLAM's reference, which early on is often keyframe 1 or 2, seconds away). The pose relative to a
  // keyframe a few frames back holds however mapping later corrects the map around it; relative to a distant one
  // it keeps the distortion the map had while the frame was tracked (measured: 5 degrees, 0.14 m ATE, on a
  // shared-renderer V2_01 whose early map was corrected later, with every keyframe's final pose within 0.15 deg).
  const int anchor = snapshot.map_id == state_.map_id() && snapshot.reference_slot >= 0 ? snapshot.reference_slot
                                                                                        : ReferenceKeyFrameSlot();
  if (anchor >= 0) {
    result->reference_kf = snapshot.keyframes[anchor].id;
    result->T_c_r = current_.T_c_w * snapshot.keyframes[anchor].T_c_w.inverse();
  }
  const SteadyClock::time_point tk = SteadyClock::now();
  MaybeInsertKeyFrame(result);
  if (trace_ != nullptr) {
    trace_->Slice("keyframe_decision", tk, SteadyClock::now(), current_.index,
                  {{"keyframe", result->keyframe ? 1.0 : 0.0},
                   {"alpha", result->entropy.alpha.value_or(std::numeric_limits<double>::quiet_NaN())}});
  }
  result->timings.keyframe_ms = MsSince(tk) - result->timings.mapping_ms;
  if (result->keyframe) {
    result->reference_kf = keyframes_.reference();  // the keyframe this frame just became
    result->T_c_r = SE3d();
  }
}

void Tracker::Lost(FrameResult* result) {
  result->method = "";
  motion_.Invalidate();
  const map::LocalMapSnapshot* snapshot = local_map_.snapshot();
  if (state_.OnLost(snapshot ? snapshot->map_keyframes : 0)) Reset(result);
}

void Tracker::MaybeInsertKeyFrame(FrameResult* result) {
  // The frame is tracked, so its last solve was the local-map refinement.
  result->entropy = keyframes_.ObserveEntropy(current_.index, refiner_.last_result());
  const int ref_slot = ReferenceKeyFrameSlot();
  if (ref_slot < 0) return;
  const map::LocalMapSnapshot& snapshot = *local_map_.snapshot();
  const KeyFrameChoice choice =
      keyframes_.Decide(current_, snapshot.keyframes[ref_slot], snapshot.map_keyframes, result->matches,
                        mapping_.AcceptsKeyFrames(), result->entropy.alpha, state_.last_recovery_frame(),
                        keyframes_.MotionSince(current_, snapshot));
  result->entropy_effect = choice.entropy;
  if (choice.verdict == KeyFrameVerdict::kWantedButMappingBusy) mapping_.InterruptBundleAdjustment();
  result->keyframe_refused_standing_still = choice.verdict == KeyFrameVerdict::kStandingStill;
  if (choice.verdict != KeyFrameVerdict::kInsert) return;
  map::NewKeyFrameMessage message = keyframes_.Insert(state_.map_id(), current_, snapshot, &keyframe_ids_);
  local_map_.TakeVisibility(&message.visibility);
  const SteadyClock::time_point ts = SteadyClock::now();
  mapping_.Send(std::move(message));
  trace::EndStage(trace_, "mapping.send", current_.index, ts, &result->timings.mapping_ms);
  result->keyframe = true;
}

void Tracker::Reset(FrameResult* result) {
  state_.OnReset();
  mapping_.Send(map::ResetMessage{state_.map_id()});
  initializer_.Restart();
  motion_.Invalidate();
  last_valid_ = false;
  keyframes_.MapReset();
  result->reset_here = true;
}

}  // namespace attslam::tracking
