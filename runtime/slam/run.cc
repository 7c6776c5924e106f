#include "runtime/slam/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "runtime/core/stopwatch.h"
#include "runtime/eval/evaluate.h"
#include "runtime/io/sequence.h"
#include "runtime/io/text_file.h"
#include "runtime/io/tum.h"
#include "runtime/pipeline/stage_thread.h"
#include "runtime/saliency/keyframe_samples.h"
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

// How a frame of a realtime replay (RunOptions::realtime) was delivered.
struct ReplayTiming {
  int dropped_before = 0;    // frames dropped just before this one (the queue overflowed while tracking was busy)
  double queue_wait_ms = 0;  // from its arrival until tracking took it
  double latency_ms = 0;     // from its arrival until its pose was out (end-to-end)
};

struct Outputs {
  std::vector<tracking::FrameResult> frames;
  std::vector<ReplayTiming> replay;  // per frame, in a realtime replay; empty otherwise
  std::vector<mapping::KeyFrameRecord> keyframes;
};

// The scale drift of one map (eval/scale_drift.h) for stats.json: the windows that counted and the ratio.
nlohmann::json ScaleDriftJson(const eval::ScaleDriftResult& d, const eval::ScaleDriftOptions& o) {
  nlohmann::json windows = nlohmann::json::array();
  for (const eval::ScaleWindow& w : d.windows) {
    if (!w.counted) continue;
    windows.push_back({{"start_s", w.start_s}, {"gt_path_m", w.gt_path_m}, {"scale", w.scale}, {"rmse_m", w.rmse_m}});
  }
  nlohmann::json j = {{"window_s", o.window_s},   {"step_s", o.step_s},          {"min_path_m", o.min_path_m},
                      {"windows_counted", d.counted}, {"min_scale", d.min_scale}, {"max_scale", d.max_scale},
                      {"ratio", nullptr},            {"windows", windows}};
  if (d.ratio) j["ratio"] = *d.ratio;
  return j;
}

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
       "keyframe_ms,mapping_ms,total_ms,saliency_ms,saliency_age,entropy_h,entropy_alpha,init_step,init_reference,"
       "init_matches,init_parallax_deg,init_h_ratio,init_failure,dropped_before,queue_wait_ms,latency_ms,map_keyframes,"
       "map_points\n";
  char buf[256];
  for (std::size_t i = 0; i < out.frames.size(); ++i) {
    const tracking::FrameResult& f = out.frames[i];
    std::snprintf(buf, sizeof(buf), "%lld,%lld,%s,%d,%d,%s,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,",
                  static_cast<long long>(f.index), static_cast<long long>(f.stamp),
                  std::string(tracking::TrackingStateName(f.state)).c_str(), f.tracked ? 1 : 0, f.map_id, f.method,
                  f.keyframe ? 1 : 0, f.matches, f.local_map_points, f.timings.orb_ms, f.timings.matching_ms,
                  f.timings.pose_ms, f.timings.keyframe_ms, f.timings.mapping_ms, f.timings.total_ms,
                  f.timings.saliency_ms, f.saliency_age);
    s << buf << OptionalField(f.entropy.h) << ',' << OptionalField(f.entropy.alpha) << ',';
    // While initialising: the initialiser's step, its reference and matches, and the two-view solve's parallax,
    // S_H / (S_H + S_F) and why it failed when one ran (issue 15's per-frame table of why initialisation waits).
    if (f.init_attempt) {
      const tracking::InitAttempt& a = *f.init_attempt;
      std::snprintf(buf, sizeof(buf), "%s,%lld,%d,", tracking::InitStepName(a.step),
                    static_cast<long long>(a.reference_index), a.matches);
      s << buf;
      if (a.solved) {
        std::snprintf(buf, sizeof(buf), "%.4f,%.4f,", a.parallax_deg, a.h_ratio);
        s << buf;
        if (a.failure != geometry::TwoViewFailure::kNone) s << geometry::TwoViewFailureName(a.failure);
      } else {
        s << ",,";
      }
    } else {
      s << ",,,,,";
    }
    if (i < out.replay.size()) {
      const ReplayTiming& r = out.replay[i];
      std::snprintf(buf, sizeof(buf), ",%d,%.4f,%.4f", r.dropped_before, r.queue_wait_ms, r.latency_ms);
      s << buf;
    } else {
      s << ",,,";
    }
    s << ',' << f.map_keyframes << ',' << f.map_points << '\n';
  }
  return s.str();
}

// The shift of one loop's stamps over the previous loop's (RunOptions::loops): the span of the frames played plus
// one frame period, so the first frame of a loop follows the last of the previous one as the next frame would.
TimestampNs LoopPeriod(const io::Sequence& sequence, std::int64_t per_loop) {
  const auto n = static_cast<std::size_t>(per_loop);
  TimestampNs frame_period = sequence.camera.rate_hz > 0
                                 ? static_cast<TimestampNs>(std::llround(1e9 / sequence.camera.rate_hz))
                                 : 50'000'000;  // EuRoC's 20 Hz when the rate is unknown
  if (n >= 2) frame_period = sequence.frames[1].t_ns - sequence.frames[0].t_ns;
  return n == 0 ? 0 : sequence.frames[n - 1].t_ns - sequence.frames[0].t_ns + frame_period;
}

// The ground truth of a looped run: the poses over the frames played (and half a period either side), repeated
// with each loop's shift, so stamps keep increasing.
Trajectory LoopGroundTruth(const Trajectory& gt, const std::vector<io::ImageFrame>& frames, std::int64_t per_loop,
                           int loops, TimestampNs period) {
  Trajectory looped;
  looped.frame = gt.frame;
  looped.source = gt.source + " (looped " + std::to_string(loops) + " times)";
  const TimestampNs first = frames.front().t_ns, last = frames[static_cast<std::size_t>(per_loop - 1)].t_ns;
  const TimestampNs half = (period - (last - first)) / 2;
  for (int loop = 0; loop < loops; ++loop) {
    for (const StampedPose& p : gt.poses) {
      if (p.t_ns < first - half || p.t_ns >= last + half) continue;
      looped.poses.push_back({p.t_ns + loop * period, p.T_w_x});
    }
  }
  return looped;
}

// Resident memory of this process in MB (/proc/self/status): now (VmRSS) and its peak so far (VmHWM).
std::pair<double, double> ResidentMemoryMb() {
  std::ifstream in("/proc/self/status");
  double rss_kb = 0, peak_kb = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) rss_kb = std::atof(line.c_str() + 6);
    if (line.rfind("VmHWM:", 0) == 0) peak_kb = std::atof(line.c_str() + 6);
  }
  return {rss_kb / 1024.0, peak_kb / 1024.0};
}

// One loop of a looped run (frames[first..] are its frames): memory at its end, the map it ends with (the totals
// of the last tracked frame's snapshot), the maps made so far and its tracking time.
nlohmann::json LoopStats(int loop, const std::vector<tracking::FrameResult>& frames, std::size_t first, bool partial) {
  const auto [rss_mb, peak_mb] = ResidentMemoryMb();
  double total_ms = 0;
  std::int64_t tracked = 0;
  int map_keyframes = 0, map_points = 0;
  std::set<int> maps;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    maps.insert(frames[i].map_id);
    if (i < first) continue;
    total_ms += frames[i].timings.total_ms;
    if (frames[i].tracked) {
      ++tracked;
      map_keyframes = frames[i].map_keyframes;
      map_points = frames[i].map_points;
    }
  }
  const std::size_t n = frames.size() - first;
  return {{"loop", loop},
          {"frames", n},
          {"complete", !partial},
          {"tracked_frames", tracked},
          {"mean_tracking_ms", n > 0 ? total_ms / static_cast<double>(n) : 0.0},
          {"rss_mb", rss_mb},
          {"peak_rss_mb", peak_mb},
          {"map_keyframes", map_keyframes},
          {"map_points", map_points},
          {"maps_so_far", maps.size()}};
}

// ate.csv: the main map's associated pairs, as the ATE compared them (the estimate Sim(3)-aligned).
constexpr const char* kAteCsvHeader = "timestamp_ns,gt_x,gt_y,gt_z,est_x,est_y,est_z,error_m\n";

std::string AteCsv(const Trajectory& gt, const Trajectory& est, const eval::EvalReport& report) {
  std::string s = kAteCsvHeader;
  char buf[256];
  for (std::size_t k = 0; k < report.association.pairs.size(); ++k) {
    const eval::PosePair& p = report.association.pairs[k];
    const Eigen::Vector3d g = gt.poses[p.gt].T_w_x.translation();
    const Eigen::Vector3d e = report.alignment.S_gt_est * est.poses[p.est].T_w_x.translation();
    std::snprintf(buf, sizeof(buf), "%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n",
                  static_cast<long long>(est.poses[p.est].t_ns), g.x(), g.y(), g.z(), e.x(), e.y(), e.z(),
                  report.ate.errors[k]);
    s += buf;
  }
  return s;
}

std::string OverlayName(const saliency::KeyframeSaliencySample& sample) {
  return "frame_" + std::to_string(sample.frame_index) + ".jpg";
}

// The saliency overlays of a few keyframes (saliency/keyframe_samples.h), one JPEG each, for `attslam report`.
Status WriteSaliencyOverlays(const std::filesystem::path& folder,
                             const std::vector<saliency::KeyframeSaliencySample>& samples) {
  if (samples.empty()) return Status::Ok();
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) return Status::IoError("cannot create " + folder.string() + ": " + ec.message());
  std::vector<unsigned char> jpeg;
  for (const saliency::KeyframeSaliencySample& sample : samples) {
    const std::filesystem::path path = folder / OverlayName(sample);
    if (!cv::imencode(".jpg", saliency::SaliencyOverlay(sample.image, sample.map), jpeg,
                      {cv::IMWRITE_JPEG_QUALITY, 85})) {
      return Status::IoError("cannot encode " + path.string() + " as JPEG");
    }
    ATTSLAM_RETURN_IF_ERROR(
        io::WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(jpeg.data()), jpeg.size())));
  }
  return Status::Ok();
}

// What a run writes into OUT; stats.json last (see run.h).
constexpr const char* kOutputFiles[] = {"trajectory.txt",       "keyframes.txt", "frames.csv",
                                        "keyframe_entropy.csv", "ate.csv",       "stats.json"};
constexpr const char* kSaliencyFolder = "saliency_keyframes";  // the overlays of saliency_keyframes/*.jpg

// Creates OUT, removes the outputs a previous run left there and checks, by writing a file, that OUT takes files.
Status PrepareOutputFolder(const std::filesystem::path& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return Status::IoError("cannot create the output folder " + out.string() + ": " + ec.message());
  // stats.json first (kOutputFiles ends with it): a run killed part-way through these removals leaves the previous
  // run's files without its stats.json, which marks them incomplete, never a stats.json beside a partial set.
  for (auto it = std::rbegin(kOutputFiles); it != std::rend(kOutputFiles); ++it) {
    const char* name = *it;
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
  std::filesystem::remove_all(out / kSaliencyFolder, ec);
  if (ec) {
    return Status::IoError("cannot remove the previous run's " + (out / kSaliencyFolder).string() + ": " +
                           ec.message());
  }
  const std::filesystem::path probe = out / ".attslam_write_check";
  if (Status st = io::WriteFileAtomic(probe, "attslam\n"); !st.ok()) {
    return Status::IoError("the output folder " + out.string() + " cannot be written: " + st.message());
  }
  std::filesystem::remove(probe, ec);
  return Status::Ok();
}

}  // namespace

Result<ThreadPinning> ParseThreadPinning(std::string_view spec, int cores) {
  ThreadPinning pin;
  if (spec.empty()) {
    pin.tracking = 0;
    pin.mapping = 1;
  } else {
    for (const std::string_view part : io::SplitOn(spec, ',')) {
      const std::size_t eq = part.find('=');
      const std::string_view name = part.substr(0, eq);
      std::optional<int>* slot = name == "tracking"   ? &pin.tracking
                                 : name == "mapping"  ? &pin.mapping
                                 : name == "saliency" ? &pin.saliency
                                                      : nullptr;
      const std::optional<long long> core =
          eq == std::string_view::npos ? std::nullopt : io::ParseInt64(part.substr(eq + 1));
      if (slot == nullptr || !core) {
        return Status::InvalidArgument("expected THREAD=CORE[,...] with THREAD tracking, mapping or saliency, got '" +
                                       std::string(part) + "'");
      }
      if (slot->has_value()) return Status::InvalidArgument(std::string(name) + " is given twice");
      if (*core < 0 || *core >= cores) {
        return Status::InvalidArgument(std::string(name) + "=" + std::to_string(*core) +
                                       ": this machine has cores 0 to " + std::to_string(cores - 1));
      }
      *slot = static_cast<int>(*core);
    }
  }
  if (!pin.saliency) pin.saliency = pin.mapping;
  return pin;
}

Result<RunSummary> RunSequence(const RunOptions& options, const std::atomic<bool>* stop,
                               const RunProgressFn& progress) {
  if (options.loops < 1) {
    return Status::InvalidArgument("loops: expected at least 1, got " + std::to_string(options.loops));
  }
  io::OpenSequenceOptions open;
  open.settings = options.settings;
  open.missing_images = options.skip_bad_frames ? io::MissingImages::kKeep : io::MissingImages::kError;
  ATTSLAM_ASSIGN_OR_RETURN(io::Sequence sequence, io::OpenSequence(options.sequence, open));
  ATTSLAM_ASSIGN_OR_RETURN(Camera camera, Camera::Create(sequence.camera));

  SystemOptions system_options = options.system;
  system_options.threads = options.threads;
  system_options.mapping_core = options.pin.mapping;
  system_options.init_on_second_core = options.init_on_second_core.value_or(options.realtime.enabled);
  system_options.saliency_core = options.pin.saliency;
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
  std::optional<trace::Recorder> recorder;  // before the System, which records into it until Finish
  if (options.trace) recorder.emplace(options.trace_capacity);
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<System> system,
                           System::Create(system_options, camera, recorder ? &*recorder : nullptr));

  ATTSLAM_RETURN_IF_ERROR(PrepareOutputFolder(options.out));
  if (options.trace) {  // checked once OUT exists, so --trace OUT/trace.json works on a first run
    const std::filesystem::path parent = options.trace->parent_path();
    std::error_code ec;
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
      return Status::NotFound("--trace " + options.trace->string() + ": the folder " + parent.string() +
                              " does not exist");
    }
  }

  std::optional<pipeline::ScopedThreadPin> tracking_pin;  // the calling thread runs tracking; unpinned at return
  if (options.pin.tracking) {
    ATTSLAM_ASSIGN_OR_RETURN(pipeline::ScopedThreadPin pin, pipeline::ScopedThreadPin::Pin(*options.pin.tracking));
    tracking_pin.emplace(std::move(pin));
  }

  const std::int64_t per_loop =
      options.max_frames >= 0
          ? std::min<std::int64_t>(options.max_frames, static_cast<std::int64_t>(sequence.frames.size()))
          : static_cast<std::int64_t>(sequence.frames.size());
  const std::int64_t total = per_loop * options.loops;
  const TimestampNs loop_period = LoopPeriod(sequence, per_loop);
  if (options.loops > 1 && sequence.ground_truth) {
    sequence.ground_truth =
        LoopGroundTruth(*sequence.ground_truth, sequence.frames, per_loop, options.loops, loop_period);
  }
  Outputs out;
  out.frames.reserve(static_cast<std::size_t>(total));
  Status input_error = Status::Ok();
  RunSummary summary;
  constexpr std::size_t kSkippedListed = 20;  // stats.json lists the first skipped frames, and counts them all
  nlohmann::json skipped = nlohmann::json::array();
  nlohmann::json loops = nlohmann::json::array();
  std::size_t loop_first_result = 0;  // out.frames index where the current loop starts
  const auto stamp_of = [&](std::int64_t i) {
    return sequence.frames[static_cast<std::size_t>(i % per_loop)].t_ns + (i / per_loop) * loop_period;
  };
  const SteadyClock::time_point run_start = SteadyClock::now();
  std::optional<ReplayPacer> pacer;
  if (options.realtime.enabled && total > 0) {
    ATTSLAM_RETURN_IF_ERROR(options.realtime.Validate());
    pacer.emplace(options.realtime, stamp_of(0), run_start);
    out.replay.reserve(static_cast<std::size_t>(total));
  }
  int dropped_since_last = 0;
  nlohmann::json dropped = nlohmann::json::array();  // the first kSkippedListed dropped frames
  for (std::int64_t i = 0; i < total; ++i) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) {
      summary.stopped = true;
      break;
    }
    const std::size_t k = static_cast<std::size_t>(i % per_loop);  // the frame of the sequence
    const TimestampNs stamp = stamp_of(i);
    ReplayTiming replay;
    bool drop = false;  // a realtime replay that has more frames waiting than its queue holds drops this one
    if (pacer) {
      const std::int64_t later = i + pacer->queue_depth();
      drop = pacer->Dropped(later < total ? std::optional<TimestampNs>(stamp_of(later)) : std::nullopt,
                            SteadyClock::now());
      if (drop) {
        ++summary.frames_dropped;
        ++dropped_since_last;
        if (dropped.size() < kSkippedListed) dropped.push_back(i);
      } else {
        replay.dropped_before = std::exchange(dropped_since_last, 0);
        replay.queue_wait_ms = pacer->WaitForArrival(stamp, stop);
      }
    }
    if (!drop) {
      Result<cv::Mat> image = sequence.LoadImage(k);
      if (!image.ok()) {
        if (!options.skip_bad_frames) {
          input_error = image.status();
          break;
        }
        if (skipped.size() < kSkippedListed) skipped.push_back({{"frame", i}, {"error", image.status().message()}});
        ++summary.frames_skipped;
        if (options.warn) options.warn("frame " + std::to_string(i) + " skipped: " + image.status().message());
      } else {
        Result<tracking::FrameResult> r = system->ProcessFrame(*image, i, stamp);
        if (!r.ok()) {
          input_error = Status(r.status().code(), "frame " + std::to_string(i) + " (" +
                                                      sequence.frames[k].path.string() + "): " + r.status().message());
          break;
        }
        out.frames.push_back(*r);
        if (pacer) {
          replay.latency_ms =
              std::chrono::duration<double, std::milli>(SteadyClock::now() - pacer->Arrival(stamp)).count();
          out.replay.push_back(replay);
        }
      }
    }
    if (static_cast<std::int64_t>(k) == per_loop - 1) {
      loops.push_back(LoopStats(static_cast<int>(i / per_loop), out.frames, loop_first_result, false));
      loop_first_result = out.frames.size();
    }
    if (progress) progress(i + 1, total);
  }
  if (loop_first_result < out.frames.size()) {
    loops.push_back(LoopStats(static_cast<int>(loops.size()), out.frames, loop_first_result, true));
  }
  system->Finish();
  // The init worker's attempts on the rows of the frames they were made on (those rows say "submitted" so far).
  if (!system->worker_init_attempts().empty()) {
    std::unordered_map<std::int64_t, std::size_t> row_of;
    for (std::size_t i = 0; i < out.frames.size(); ++i) row_of[out.frames[i].index] = i;
    for (const tracking::Tracker::FrameInitAttempt& a : system->worker_init_attempts()) {
      const auto it = row_of.find(a.frame_index);
      if (it != row_of.end()) out.frames[it->second].init_attempt = a.attempt;
    }
  }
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
  std::int64_t after_init = 0, tracked_after_init = 0, lost_frames = 0, still_refused = 0;
  nlohmann::json initializations = nlohmann::json::array();  // every two-view solve that made a map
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
    if (f.keyframe_refused_standing_still) ++still_refused;
    if (f.init_solve) {
      const tracking::InitSolve& is = *f.init_solve;
      initializations.push_back({{"frame", f.index},
                                 {"reference_frame", is.reference_index},
                                 {"model", std::string(geometry::TwoViewModelName(is.model))},
                                 {"h_ratio", is.h_ratio},
                                 {"parallax_deg", is.parallax_deg},
                                 {"matches", is.matches},
                                 {"triangulated", is.triangulated},
                                 {"depth_spread_p90_p10", is.depth_spread},
                                 {"kept_by_mapping", f.initialized_here}});
      // With the init worker, keyframe 2 is an earlier frame than the one that started on the map.
      if (is.frame_index != f.index) initializations.back()["keyframe2_frame"] = is.frame_index;
    }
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
  j["format"] = kRunFormat;
  j["format_version"] = kRunFormatVersion;
  j["sequence"] = sequence.root.string();
  j["layout"] = std::string(io::DatasetLayoutName(sequence.layout));
  j["threads"] = options.threads;
  j["frames"] = summary.frames;
  j["frames_skipped"] = summary.frames_skipped;
  j["skipped"] = skipped;
  j["loops"] = loops;
  j["tracked_frames"] = summary.tracked_frames;
  j["tracked_ratio_after_init"] = summary.tracked_ratio_after_init;
  j["initialized_at_frame"] = summary.initialized_at_frame;
  j["initialized_at_s"] = summary.initialized_at_s;
  j["initializations"] = initializations;
  j["lost_frames"] = lost_frames;
  j["recoveries"] = summary.recoveries;
  j["resets"] = summary.resets;
  j["maps"] = tracked_per_map.size();
  j["keyframes"] = summary.keyframes;
  j["keyframes_refused_standing_still"] = still_refused;
  j["map_points"] = summary.map_points;
  j["stopped_early"] = summary.stopped;
  j["input_error"] = input_error.ok() ? "" : input_error.message();
  if (options.pin.any() || options.threads == 2) {
    const auto core = [](const std::optional<int>& c) { return c ? nlohmann::json(*c) : nlohmann::json(nullptr); };
    j["pinning"] = {
        {"tracking", core(options.pin.tracking)},
        {"mapping", core(options.threads == 2 ? options.pin.mapping : std::nullopt)},
        {"saliency", core(options.threads == 2 ? options.pin.saliency : std::nullopt)},
        {"tracking_pin_status",
         tracking_pin ? (tracking_pin->status().ok() ? "ok" : tracking_pin->status().message()) : "not pinned"}};
  }
  if (recorder) {
    nlohmann::json tracks = nlohmann::json::object();
    for (const auto& t : recorder->tracks()) {
      tracks[t->name()] = {{"recorded", t->recorded()}, {"overwritten", t->overwritten()}};
    }
    j["trace"] = {
        {"path", options.trace->string()}, {"capacity_per_thread", options.trace_capacity}, {"threads", tracks}};
  }
  if (pacer) {
    std::vector<double> wait_ms, latency_ms;
    for (const ReplayTiming& r : out.replay) {
      wait_ms.push_back(r.queue_wait_ms);
      latency_ms.push_back(r.latency_ms);
    }
    j["realtime"] = {{"rate", options.realtime.rate},
                     {"policy", options.realtime.PolicyName()},
                     {"frames_dropped", summary.frames_dropped},
                     {"dropped", dropped},
                     {"queue_wait_ms", TimeStats(std::move(wait_ms))},
                     {"latency_ms", TimeStats(std::move(latency_ms))}};
  }
  // Mean tracking time as the Attention-SLAM paper defines it: total tracking time / frames.
  j["tracking_time_ms"] = TimeStats(total_ms);
  j["tracking_time_ms"]["total"] = std::accumulate(total_ms.begin(), total_ms.end(), 0.0);
  j["saliency"] = {{"source", system_options.saliency.ToString()}, {"floor", system_options.tracking.weights.floor}};
  const std::vector<saliency::KeyframeSaliencySample> saliency_samples = system->SaliencySamples();
  j["saliency"]["keyframe_overlays"] = nlohmann::json::array();
  for (const saliency::KeyframeSaliencySample& sample : saliency_samples) {
    j["saliency"]["keyframe_overlays"].push_back(
        {{"frame", sample.frame_index}, {"file", std::string(kSaliencyFolder) + "/" + OverlayName(sample)}});
  }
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

  std::string ate_csv = kAteCsvHeader;  // the header alone without ground truth
  if (sequence.ground_truth && main_map >= 0 && main_count >= 3) {
    eval::EvalOptions eval_options;
    eval_options.alignment = eval::Alignment::kSim3;
    eval_options.scale_windows = eval::ScaleDriftOptions{};
    // The camera's ground truth (T_w_c = T_w_b T_b_c), once, so that ate.csv holds the positions the ATE compared.
    const Trajectory gt_camera = sequence.ground_truth->frame == "body"
                                     ? eval::BodyToCamera(*sequence.ground_truth, sequence.camera.T_b_c)
                                     : *sequence.ground_truth;
    // Each map has its own scale and frame, so each is aligned on its own; "ate" is the main map's (the one with
    // the most tracked frames), "ate_all_maps" pools the errors of every map of 3 or more tracked frames, so a
    // short broken map after a reset still counts.
    nlohmann::json per_map = nlohmann::json::array();
    double all_sum2 = 0;
    std::size_t all_pairs = 0;
    for (const auto& [map_id, count] : tracked_per_map) {
      if (count < 3) continue;
      const Trajectory estimate = FinalTrajectory(out, map_id, false);
      Result<eval::EvalReport> report = eval::Evaluate(gt_camera, estimate, eval_options);
      if (!report.ok()) {
        per_map.push_back({{"map_id", map_id}, {"tracked_frames", count}, {"error", report.status().message()}});
        if (map_id == main_map) j["ate"] = {{"error", report.status().message()}};
        continue;
      }
      const eval::ErrorStats& e = report->ate.translation;
      all_sum2 += e.rmse * e.rmse * static_cast<double>(e.count);
      all_pairs += e.count;
      const nlohmann::json drift = ScaleDriftJson(*report->scale_drift, *eval_options.scale_windows);
      per_map.push_back({{"map_id", map_id},
                         {"tracked_frames", count},
                         {"pairs", e.count},
                         {"rmse_m", e.rmse},
                         {"scale", report->alignment.scale},
                         {"window_scale_ratio", drift["ratio"]}});
      if (map_id != main_map) continue;
      ate_csv = AteCsv(gt_camera, estimate, *report);
      summary.ate_rmse_m = e.rmse;
      summary.window_scale_ratio = report->scale_drift->ratio;
      j["ate"] = {{"rmse_m", e.rmse},
                  {"mean_m", e.mean},
                  {"median_m", e.median},
                  {"max_m", e.max},
                  {"pairs", e.count},
                  {"scale", report->alignment.scale},
                  {"alignment", "sim3"},
                  {"frame", "camera"},
                  {"map_id", main_map},
                  {"window_scale", drift}};
    }
    j["ate_per_map"] = per_map;
    if (all_pairs > 0) {
      j["ate_all_maps"] = {{"rmse_m", std::sqrt(all_sum2 / static_cast<double>(all_pairs))}, {"pairs", all_pairs}};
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
  keep_first(io::WriteFileAtomic(options.out / "ate.csv", ate_csv));
  keep_first(WriteSaliencyOverlays(options.out / kSaliencyFolder, saliency_samples));
  if (recorder) keep_first(io::WriteFileAtomic(*options.trace, recorder->Json()));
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
