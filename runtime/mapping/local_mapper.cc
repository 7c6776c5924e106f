#include "runtime/mapping/local_mapper.h"

#include <string>
#include <utility>
#include <variant>

#include "runtime/core/stopwatch.h"
#include "runtime/mapping/keyframe_culling.h"
#include "runtime/mapping/keyframe_insertion.h"

namespace attslam::mapping {

namespace {

// std::visit with one lambda per alternative. No catch-all: a message type without a handler does not compile.
template <class... Handlers>
struct Overloaded : Handlers... {
  using Handlers::operator()...;
};
// C++20 deduces this from an aggregate initialiser by itself, but clang 14 does not implement that (P1816).
template <class... Handlers>
Overloaded(Handlers...) -> Overloaded<Handlers...>;

void AppendKeyFrameRecords(const map::Map& m, FinalPoseSolver* final_poses, std::vector<KeyFrameRecord>* out) {
  for (const auto& kf : m.keyframes()) {
    out->push_back(
        {m.map_id(), kf->id(), kf->data->frame_index, kf->data->stamp, final_poses->FinalPose(*kf), kf->bad});
  }
}

}  // namespace

Status LocalMapperOptions::Validate() const {
  if (triangulation_neighbours < 1 || fusion_neighbours < 1 || fusion_second_neighbours < 0) {
    return Status::InvalidArgument("mapping neighbour counts: expected >= 1");
  }
  if (!(triangulation_ratio > 0 && triangulation_ratio <= 1)) {
    return Status::InvalidArgument("mapping.triangulation_ratio: expected in (0, 1], got " +
                                   std::to_string(triangulation_ratio));
  }
  if (!(triangulation_min_baseline >= 0 && triangulation_min_baseline < 1)) {
    return Status::InvalidArgument("mapping.triangulation_min_baseline: expected in [0, 1), got " +
                                   std::to_string(triangulation_min_baseline));
  }
  if (!(redundancy_ratio > 0 && redundancy_ratio <= 1)) {
    return Status::InvalidArgument("mapping.redundancy_ratio: expected in (0, 1]");
  }
  if (initial_ba_iterations < 1) return Status::InvalidArgument("mapping.initial_ba_iterations: expected >= 1");
  return local_ba.Validate();
}

LocalMapper::LocalMapper(const LocalMapperOptions& options, const Camera& camera, const frontend::ScalePyramid& pyramid,
                         kernels::Isa isa, PublishFn publish, pipeline::InterruptFlag* ba_interrupt)
    : options_(options),
      publish_(std::move(publish)),
      ba_interrupt_(ba_interrupt),
      refresher_(isa, pyramid),
      triangulator_(camera, pyramid, isa, options.triangulation_neighbours, options.triangulation_ratio,
                    options.triangulation_min_baseline),
      fuser_(camera, pyramid, isa, options.fusion_neighbours, options.fusion_second_neighbours),
      bundle_adjuster_(camera, pyramid),
      final_poses_({camera.fx(), camera.fy(), camera.cx(), camera.cy()}, pyramid) {}

LocalMapper::~LocalMapper() = default;

void LocalMapper::Process(map::MappingMessage message, bool more_pending) {
  const SteadyClock::time_point t0 = SteadyClock::now();
  const char* kind = std::visit(Overloaded{
                                    [](const map::InitialMapMessage&) { return "message.initial_map"; },
                                    [](const map::NewKeyFrameMessage&) { return "message.keyframe"; },
                                    [](const map::ResetMessage&) { return "message.reset"; },
                                    [](const map::EndOfStreamMessage&) { return "message.end_of_stream"; },
                                },
                                message);
  std::visit(Overloaded{
                 [&](const map::InitialMapMessage& m) { OnInitialMap(m); },
                 [&](const map::NewKeyFrameMessage& m) { OnNewKeyFrame(m, more_pending); },
                 [&](const map::ResetMessage& m) { StartMap(m.new_map_id); },
                 [&](const map::EndOfStreamMessage&) {},  // the pipeline stops the stage; nothing is left to do
             },
             message);
  trace::EndStage(trace_, kind, -1, t0, &stats_.total_ms, {{"more_pending", more_pending ? 1.0 : 0.0}});
}

void LocalMapper::StartMap(int map_id) {
  if (map_ && map_->map_id() == map_id) {
    if (map_->keyframes().empty()) return;
  }
  if (map_ && !map_->keyframes().empty()) AppendKeyFrameRecords(*map_, &final_poses_, &finished_keyframes_);
  map_ = std::make_unique<map::Map>(map_id);
  recent_points_.Clear();
}

void LocalMapper::OnInitialMap(const map::InitialMapMessage& message) {
  StartMap(message.map_id);
  if (!map_->keyframes().empty()) {  // an earlier attempt on this map id failed: start it afresh
    map_ = std::make_unique<map::Map>(message.map_id);
    recent_points_.Clear();
  }
  ++stats_.initial_maps;
  const InitialKeyFrames kfs = InsertInitialMap(message, &refresher_, map_.get());

  // Full BA of the two views (ORB-SLAM's GlobalBundleAdjustment after initialisation: 20 iterations with Huber),
  // keyframe 1 fixed as the gauge: the local-BA schedule with its first stage only.
  const BaWindow window = InitialWindow(*map_, kfs.kf1, kfs.kf2);
  bundle_adjuster_.Build(window);
  kernels::ba::LocalBaOptions initial = options_.local_ba;
  initial.first_iterations = options_.initial_ba_iterations;
  initial.second_iterations = 0;
  const SteadyClock::time_point tb = SteadyClock::now();
  const Result<kernels::ba::LocalBaSummary> summary = bundle_adjuster_.Solve(initial, nullptr);
  trace::EndStage(trace_, "initial_ba", message.kf2->frame_index, tb, &stats_.ba_ms,
                  {{"iterations", summary.ok() ? static_cast<double>(summary->first.iterations) : 0.0},
                   {"points", static_cast<double>(window.points.size())}});
  if (summary.ok()) bundle_adjuster_.WriteBack(window, map_.get());

  const double median_depth = MedianDepth(*kfs.kf1);
  const int tracked = kfs.kf2->NumPointsWithObservations(1);
  if (!summary.ok() || median_depth <= 0 || tracked < options_.initial_min_points) {
    ++stats_.failed_initial_maps;
    map_ = std::make_unique<map::Map>(message.map_id);
    PublishEmpty(message.map_id);
    return;
  }
  ScaleInitialMap(median_depth, kfs.kf2, window.points);
  for (map::MapPoint* p : window.points) refresher_.UpdateGeometry(p);
  map::Map::UpdateConnections(kfs.kf1);
  map::Map::UpdateConnections(kfs.kf2);
  stats_.keyframes_inserted += 2;
  stats_.points_created += map_->NumGoodPoints();
  Publish(kfs.kf2);
}

void LocalMapper::OnNewKeyFrame(const map::NewKeyFrameMessage& message, bool more_pending) {
  if (!map_ || map_->map_id() != message.map_id || map_->keyframes().empty()) return;  // for a map given up
  const std::int64_t frame = message.data->frame_index;
  SteadyClock::time_point t = SteadyClock::now();
  map::KeyFrame* kf = InsertKeyFrame(message, &refresher_, map_.get());
  ++stats_.keyframes_inserted;
  trace::EndStage(trace_, "insert_keyframe", frame, t, nullptr);
  t = SteadyClock::now();
  const int culled = recent_points_.Cull(kf->id(), map_.get());
  stats_.points_culled += culled;
  trace::EndStage(trace_, "cull_points", frame, t, nullptr, {{"culled", static_cast<double>(culled)}});
  t = SteadyClock::now();
  const int created = triangulator_.Run(kf, &refresher_, map_.get(), &recent_points_);
  stats_.points_created += created;
  trace::EndStage(trace_, "triangulate", frame, t, nullptr, {{"created", static_cast<double>(created)}});
  if (!more_pending) {
    t = SteadyClock::now();
    const int fused = fuser_.FuseWithNeighbours(kf, &refresher_, map_.get());
    stats_.points_fused += fused;
    trace::EndStage(trace_, "fuse", frame, t, nullptr, {{"fused", static_cast<double>(fused)}});
    if (ba_interrupt_ != nullptr) ba_interrupt_->Clear();
    LocalBundleAdjustment(kf, frame);
    if (options_.cull_keyframes) {
      t = SteadyClock::now();
      const int culled_kfs = CullRedundantKeyFrames(kf, options_.redundancy_ratio, map_.get());
      stats_.keyframes_culled += culled_kfs;
      trace::EndStage(trace_, "cull_keyframes", frame, t, nullptr, {{"culled", static_cast<double>(culled_kfs)}});
    }
  }
  t = SteadyClock::now();
  Publish(kf);
  trace::EndStage(trace_, "publish_snapshot", frame, t, nullptr);
}

void LocalMapper::LocalBundleAdjustment(map::KeyFrame* kf, std::int64_t frame) {
  const BaWindow window = LocalWindow(kf);
  if (!window.HasWork()) return;
  bundle_adjuster_.Build(window);
  const SteadyClock::time_point tb = SteadyClock::now();
  const Result<kernels::ba::LocalBaSummary> summary =
      bundle_adjuster_.Solve(options_.local_ba, ba_interrupt_ != nullptr ? ba_interrupt_->atomic() : nullptr);
  trace::EndStage(
      trace_, "local_ba", frame, tb, &stats_.ba_ms,
      {{"first_iterations", summary.ok() ? static_cast<double>(summary->first.iterations) : 0.0},
       {"second_iterations", summary.ok() ? static_cast<double>(summary->second.iterations) : 0.0},
       {"interrupted", summary.ok() && summary->second_stage == kernels::ba::SecondStage::kInterrupted ? 1.0 : 0.0},
       {"keyframes", static_cast<double>(window.keyframes.size())},
       {"points", static_cast<double>(window.points.size())}});
  ++stats_.local_ba_runs;
  if (!summary.ok()) return;  // the first stage failed: the map keeps its estimate
  // A failed second stage (kFailed) keeps the first stage's estimate, which is written back like a full run.
  if (summary->second_stage == kernels::ba::SecondStage::kInterrupted) ++stats_.local_ba_interrupted;
  bundle_adjuster_.WriteBack(window, map_.get());
  for (map::MapPoint* p : window.points) refresher_.UpdateGeometry(p);
}

void LocalMapper::Publish(const map::KeyFrame* newest) {
  publish_(map::BuildLocalMapSnapshot(*map_, newest, ++version_, options_.snapshot));
}

void LocalMapper::PublishEmpty(int map_id) {
  auto snap = std::make_shared<map::LocalMapSnapshot>();
  snap->version = ++version_;
  snap->map_id = map_id;
  publish_(std::move(snap));
}

std::vector<KeyFrameRecord> LocalMapper::KeyFrames() const {
  std::vector<KeyFrameRecord> out = finished_keyframes_;
  FinalPoseSolver final_poses = final_poses_;  // its scratch is the only state
  if (map_) AppendKeyFrameRecords(*map_, &final_poses, &out);
  return out;
}

}  // namespace attslam::mapping
