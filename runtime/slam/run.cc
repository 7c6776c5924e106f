#include "runtime/slam/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/core/stopwatch.h"
#include "runtime/eval/evaluate.h"
#include "runtime/io/sequence.h"
#include "runtime/io/text_file.h"
#include "runtime/io/tum.h"
#include "runtime/slam/entropy_report.h"

namespace attslam::slam {

namespace {

// The q-quantile of sorted values by linear interpolation between order statistics (numpy's default).
double Quantile(const std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

nlohmann::json TimeStats(std::vector<double> v) {
  std::sort(v.begin(), v.end());  // once, for every quantile
  return {{"mean", Mean(v)},
          {"median", Quantile(v, 0.5)},
          {"p90", Quantile(v, 0.9)},
          {"p99", Quantile(v, 0.99)},
          {"max", v.empty() ? 0.0 : v.back()}};
}

struct Outputs {
  std::vector<tracking::FrameResult> frames;
  std::vector<mapping::KeyFrameRecord> keyframes;
};

// Final camera poses of the tracked frames: relative to their reference keyframe when it is known.
Trajectory FinalTrajectory(const Outputs& out, int map_id, bool all_maps) {
  std::unordered_map<map::KeyFrameId, const mapping::KeyFrameRecord*> kf_by_id;
  for (const auto& kf : out.keyframes) kf_by_id[kf.id] = &kf;
  Trajectory t;
  t.frame = "camera";
  for (const tracking::FrameResult& f : out.frames) {
    if (!f.tracked || (!all_maps && f.map_id != map_id)) continue;
    SE3d T_c_w = f.T_c_w;
    const auto it = kf_by_id.find(f.reference_kf);
    if (it != kf_by_id.end() && it->second->map_id == f.map_id) T_c_w = f.T_c_r * it->second->T_c_w;
    t.poses.push_back({f.stamp, T_c_w.inverse()});
  }
  return t;
}

std::string FramesCsv(const Outputs& out) {
  std::ostringstream s;
  s << "index,timestamp_ns,state,tracked,map_id,method,keyframe,matches,local_map_points,orb_ms,matching_ms,pose_ms,"
       "keyframe_ms,mapping_ms,total_ms,saliency_ms,saliency_age,entropy_h,entropy_alpha\n";
  char buf[256];
  for (const tracking::FrameResult& f : out.frames) {
    std::snprintf(buf, sizeof(buf), "%lld,%lld,%s,%d,%d,%s,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,",
                  static_cast<long long>(f.index), static_cast<long long>(f.stamp),
                  std::string(tracking::TrackingStateName(f.state)).c_str(), f.tracked ? 1 : 0, f.map_id, f.method,
                  f.keyframe ? 1 : 0, f.matches, f.local_map_points, f.timings.orb_ms, f.timings.matching_ms,
                  f.timings.pose_ms, f.timings.keyframe_ms, f.timings.mapping_ms, f.timings.total_ms,
                  f.timings.saliency_ms, f.saliency_age);
    s << buf << OptionalField(f.entropy.h) << ',' << OptionalField(f.entropy.alpha) << '\n';
  }
  return s.str();
}

// What a run writes into OUT; stats.json last (see run.h).
constexpr const char* kOutputFiles[] = {"trajectory.txt", "keyframes.txt", "frames.csv", "keyframe_entropy.csv",
                                        "stats.json"};

// Creates OUT, removes the outputs a previous run left there and checks, by writing a file, that OUT takes files.
Status PrepareOutputFolder(const std::filesystem::path& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return Status::IoError("cannot create the output folder " + out.string() + ": " + ec.message());
  for (const char* name : kOutputFiles) {
    std::filesystem::remove(out / name, ec);
    if (ec) {
      return Status::IoError("cannot remove the previous run's " + (out / name).string() + ": " + ec.message());
    }
  }
  // Temporary siblings (".stats.json.tmp-<random>", io::WriteFileAtomic) of a run killed while writing.
  std::vector<std::filesystem::path> leftovers;
  for (std::filesystem::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    for (const char* name : kOutputFiles) {
      if (file.rfind("." + std::string(name) + ".tmp-", 0) == 0) leftovers.push_back(it->path());
    }
  }
  for (const std::filesystem::path& p : leftovers) std::filesystem::remove(p, ec);
  const std::filesystem::path probe = out / ".attslam_write_check";
  if (Status st = io::WriteFileAtomic(probe, "attslam\n"); !st.ok()) {
    return Status::IoError("the output folder " + out.string() + " cannot be written: " + st.message());
  }
  std::filesystem::remove(probe, ec);
  return Status::Ok();
}

}  // namespace

Result<RunSummary> RunSequence(const RunOptions& options, const std::atomic<bool>* stop,
                               const RunProgressFn& progress) {
  io::OpenSequenceOptions open;
  open.settings = options.settings;
  open.missing_images = options.skip_bad_frames ? io::MissingImages::kKeep : io::MissingImages::kError;
  ATTSLAM_ASSIGN_OR_RETURN(io::Sequence sequence, io::OpenSequence(options.sequence, open));
  ATTSLAM_ASSIGN_OR_RETURN(Camera camera, Camera::Create(sequence.camera));

  SystemOptions system_options = options.system;
  system_options.threads = options.threads;
  system_options.pin_cores = options.pin_cores;
  system_options.tracking.two_view.seed = options.seed;
  if (sequence.orb) system_options.tracking.orb = *sequence.orb;
  sequence.entropy.ApplyTo(&system_options.tracking.entropy);
  options.entropy.ApplyTo(&system_options.tracking.entropy);
  if (sequence.saliency.source) {
    Result<saliency::SaliencySpec> spec = saliency::SaliencySpec::Parse(*sequence.saliency.source);
    if (!spec.ok()) {
      return Status(spec.status().code(),
                    sequence.calibration_source + ": Saliency.source: " + spec.status().message());
    }
    system_options.saliency = *spec;
  }
  if (sequence.saliency.floor) system_options.tracking.weights.floor = *sequence.saliency.floor;
  if (options.saliency) system_options.saliency = *options.saliency;
  if (options.saliency_floor) system_options.tracking.weights.floor = *options.saliency_floor;
  if (sequence.camera.rate_hz > 0) {
    // ORB-SLAM's mMaxFrames is the frame rate: a keyframe at least every second.
    system_options.tracking.keyframes.max_frames = static_cast<int>(std::lround(sequence.camera.rate_hz));
  }
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<System> system, System::Create(system_options, camera));

  ATTSLAM_RETURN_IF_ERROR(PrepareOutputFolder(options.out));

  const std::int64_t total =
      options.max_frames >= 0
          ? std::min<std::int64_t>(options.max_frames, static_cast<std::int64_t>(sequence.frames.size()))
          : static_cast<std::int64_t>(sequence.frames.size());
  Outputs out;
  out.frames.reserve(static_cast<std::size_t>(total));
  Status input_error = Status::Ok();
  RunSummary summary;
  constexpr std::size_t kSkippedListed = 20;  // stats.json lists the first skipped frames, and counts them all
  nlohmann::json skipped = nlohmann::json::array();
  const SteadyClock::time_point run_start = SteadyClock::now();
  for (std::int64_t i = 0; i < total; ++i) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) {
      summary.stopped = true;
      break;
    }
    Result<cv::Mat> image = sequence.LoadImage(static_cast<std::size_t>(i));
    if (!image.ok()) {
      if (!options.skip_bad_frames) {
        input_error = image.status();
        break;
      }
      if (skipped.size() < kSkippedListed) skipped.push_back({{"frame", i}, {"error", image.status().message()}});
      ++summary.frames_skipped;
      if (options.warn) options.warn("frame " + std::to_string(i) + " skipped: " + image.status().message());
      if (progress) progress(i + 1, total);
      continue;
    }
    Result<tracking::FrameResult> r =
        system->ProcessFrame(*image, i, sequence.frames[static_cast<std::size_t>(i)].t_ns);
    if (!r.ok()) {
      input_error = Status(r.status().code(), "frame " + std::to_string(i) + " (" +
                                                  sequence.frames[static_cast<std::size_t>(i)].path.string() +
                                                  "): " + r.status().message());
      break;
    }
    out.frames.push_back(*r);
    if (progress) progress(i + 1, total);
  }
  system->Finish();
  const double wall_s = MsSince(run_start) / 1000.0;
  if (input_error.ok()) {
    // A saliency map that failed on the second core after the last frame was tracked.
    if (std::optional<Status> failure = system->saliency_failure()) input_error = *failure;
  }
  out.keyframes = system->KeyFrames();

  // Statistics.
  summary.frames = static_cast<std::int64_t>(out.frames.size());
  std::vector<double> total_ms, saliency_ms, orb_ms, matching_ms, pose_ms, keyframe_ms, mapping_ms;
  std::map<int, std::int64_t> tracked_per_map;
  std::int64_t after_init = 0, tracked_after_init = 0, lost_frames = 0;
  bool initialized = false;
  for (const tracking::FrameResult& f : out.frames) {
    total_ms.push_back(f.timings.total_ms);
    saliency_ms.push_back(f.timings.saliency_ms);
    orb_ms.push_back(f.timings.orb_ms);
    matching_ms.push_back(f.timings.matching_ms);
    pose_ms.push_back(f.timings.pose_ms);
    keyframe_ms.push_back(f.timings.keyframe_ms);
    mapping_ms.push_back(f.timings.mapping_ms);
    if (f.initialized_here && summary.initialized_at_frame < 0) {
      summary.initialized_at_frame = f.index;
      summary.initialized_at_s = NsToSeconds(f.stamp - out.frames.front().stamp);
    }
    if (f.initialized_here) initialized = true;
    if (initialized) {
      ++after_init;
      if (f.tracked) ++tracked_after_init;
    }
    if (f.tracked) {
      ++summary.tracked_frames;
      ++tracked_per_map[f.map_id];
    }
    if (f.state == tracking::TrackingState::kLost) ++lost_frames;
    if (f.recovered_here) ++summary.recoveries;
  }
  summary.tracked_ratio_after_init =
      after_init > 0 ? static_cast<double>(tracked_after_init) / static_cast<double>(after_init) : 0.0;
  for (const auto& kf : out.keyframes) summary.keyframes += kf.culled ? 0 : 1;
  summary.map_points = system->map_points();
  summary.resets = system->resets();
  summary.mean_tracking_ms = Mean(total_ms);

  int main_map = -1;
  std::int64_t main_count = 0;
  for (const auto& [map_id, count] : tracked_per_map) {
    if (count > main_count) {
      main_map = map_id;
      main_count = count;
    }
  }

  nlohmann::json j;
  j["sequence"] = sequence.root.string();
  j["layout"] = std::string(io::DatasetLayoutName(sequence.layout));
  j["threads"] = options.threads;
  j["frames"] = summary.frames;
  j["frames_skipped"] = summary.frames_skipped;
  j["skipped"] = skipped;
  j["tracked_frames"] = summary.tracked_frames;
  j["tracked_ratio_after_init"] = summary.tracked_ratio_after_init;
  j["initialized_at_frame"] = summary.initialized_at_frame;
  j["initialized_at_s"] = summary.initialized_at_s;
  j["lost_frames"] = lost_frames;
  j["recoveries"] = summary.recoveries;
  j["resets"] = summary.resets;
  j["maps"] = tracked_per_map.size();
  j["keyframes"] = summary.keyframes;
  j["map_points"] = summary.map_points;
  j["stopped_early"] = summary.stopped;
  j["input_error"] = input_error.ok() ? "" : input_error.message();
  // Mean tracking time as the Attention-SLAM paper defines it: total tracking time / frames.
  j["tracking_time_ms"] = TimeStats(total_ms);
  j["tracking_time_ms"]["total"] = std::accumulate(total_ms.begin(), total_ms.end(), 0.0);
  j["saliency"] = {{"source", system_options.saliency.ToString()}, {"floor", system_options.tracking.weights.floor}};
  // The second core's load: CPU seconds of the threads beside tracking over the run's wall time.
  j["cpu_s"] = {{"wall", wall_s}, {"mapping_thread", system->mapping_cpu_s()}};
  if (const SaliencyStageStats* st = system->saliency_stage_stats()) {
    j["cpu_s"]["saliency_thread"] = st->cpu_s;
    j["cpu_s"]["second_core_load"] = wall_s > 0 ? (st->cpu_s + system->mapping_cpu_s()) / wall_s : 0.0;
    j["saliency"]["stage"] = {{"maps", st->maps},
                              {"map_ms", TimeStats(st->map_ms)},
                              {"frames_skipped", st->frames_skipped},
                              {"frames_deferred_mapping_busy", st->frames_deferred},
                              {"frames_dropped_queue_full", st->frames_dropped},
                              {"keyframes_own_map", st->keyframes_own_map},
                              {"keyframes_other_map", st->keyframes_other_map}};
  }
  j["stage_time_ms"] = {
      {"saliency", TimeStats(saliency_ms)},          {"orb", TimeStats(orb_ms)},
      {"matching", TimeStats(matching_ms)},          {"pose_optimization", TimeStats(pose_ms)},
      {"keyframe_decision", TimeStats(keyframe_ms)}, {"mapping_on_tracking_thread", TimeStats(mapping_ms)}};
  const std::vector<KeyFrameEntropy> keyframe_entropy = KeyFrameEntropies(out.frames, out.keyframes);
  const EntropySummary entropy = SummarizeEntropy(system_options.tracking.entropy, out.frames, keyframe_entropy);
  auto json_or_null = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  j["entropy"] = {{"mode", std::string(EntropyModeName(entropy.options.mode))},
                  {"threshold", entropy.options.threshold},
                  {"vetoed", entropy.vetoed},
                  {"triggered", entropy.triggered},
                  {"keyframes_with_covariance", entropy.keyframes_with_covariance},
                  {"beta", json_or_null(entropy.beta)},
                  {"beta_log_det_mean", json_or_null(entropy.beta_log_det_mean)},
                  {"beta_reading", kBetaReading}};
  const mapping::MappingStats& ms = system->mapping_stats();
  j["mapping"] = {{"keyframes_inserted", ms.keyframes_inserted},
                  {"keyframes_culled", ms.keyframes_culled},
                  {"points_created", ms.points_created},
                  {"points_culled", ms.points_culled},
                  {"points_fused", ms.points_fused},
                  {"local_ba_runs", ms.local_ba_runs},
                  {"local_ba_interrupted", ms.local_ba_interrupted},
                  {"initial_maps", ms.initial_maps},
                  {"failed_initial_maps", ms.failed_initial_maps},
                  {"total_ms", ms.total_ms},
                  {"ba_ms", ms.ba_ms}};

  if (sequence.ground_truth && main_map >= 0 && main_count >= 3) {
    eval::EvalOptions eval_options;
    eval_options.alignment = eval::Alignment::kSim3;
    if (sequence.ground_truth->frame == "body") eval_options.gt_T_b_c = sequence.camera.T_b_c;
    const Trajectory est = FinalTrajectory(out, main_map, false);
    Result<eval::EvalReport> report = eval::Evaluate(*sequence.ground_truth, est, eval_options);
    if (report.ok()) {
      summary.ate_rmse_m = report->ate.translation.rmse;
      j["ate"] = {{"rmse_m", report->ate.translation.rmse},
                  {"mean_m", report->ate.translation.mean},
                  {"median_m", report->ate.translation.median},
                  {"max_m", report->ate.translation.max},
                  {"pairs", report->ate.translation.count},
                  {"scale", report->alignment.scale},
                  {"alignment", "sim3"},
                  {"frame", "camera"},
                  {"map_id", main_map}};
    } else {
      j["ate"] = {{"error", report.status().message()}};
    }
  }
  summary.stats_json = j.dump(2);

  Trajectory keyframes;
  keyframes.frame = "camera";
  for (const auto& kf : out.keyframes) {
    if (!kf.culled) keyframes.poses.push_back({kf.stamp, kf.T_c_w.inverse()});
  }
  std::sort(keyframes.poses.begin(), keyframes.poses.end(),
            [](const StampedPose& a, const StampedPose& b) { return a.t_ns < b.t_ns; });
  // Every file is tried, so one that fails (disk full) costs only itself; stats.json only after all the others.
  Status write_error = Status::Ok();
  auto keep_first = [&write_error](Status st) {
    if (write_error.ok() && !st.ok()) write_error = std::move(st);
  };
  keep_first(io::WriteTumTrajectory(options.out / "trajectory.txt", FinalTrajectory(out, -1, true)));
  keep_first(io::WriteTumTrajectory(options.out / "keyframes.txt", keyframes));
  keep_first(io::WriteFileAtomic(options.out / "frames.csv", FramesCsv(out)));
  keep_first(io::WriteFileAtomic(options.out / "keyframe_entropy.csv", KeyFrameEntropyCsv(keyframe_entropy)));
  if (write_error.ok()) keep_first(io::WriteFileAtomic(options.out / "stats.json", summary.stats_json + "\n"));
  if (!write_error.ok()) {
    std::string message = "writing the outputs: " + write_error.message();
    if (write_error.message().find("stats.json") == std::string::npos) {
      message += " (stats.json was not written, so the outputs of this run are incomplete)";
    }
    if (!input_error.ok()) message += "; the run had stopped at: " + input_error.message();
    return Status::IoError(message);
  }
  if (!input_error.ok()) return input_error;
  return summary;
}

}  // namespace attslam::slam
