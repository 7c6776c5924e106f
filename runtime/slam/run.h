// `attslam run` as a library call: a sequence folder in, SLAM outputs out.
//
//   OUT/trajectory.txt  every tracked frame, TUM format, T_w_c of the camera; a frame's pose follows the final pose
//                       of the newest keyframe when it was tracked (T_w_c = (T_c_r T_r_w)^-1, as ORB-SLAM saves
//                       trajectories; a culled keyframe's pose solved again against the final map)
//   OUT/keyframes.txt   the keyframes left at the end, TUM format
//   OUT/frames.csv      one row per frame: state, method, matches, keyframe flag, per-stage times, saliency map age,
//                       the pose entropy H and the entropy ratio alpha (empty when not computed)
//   OUT/keyframe_entropy.csv  one row per keyframe made: the log-determinant of its motion's covariance and its
//                       entropy (slam/entropy_report.h)
//   OUT/ate.csv         with ground truth: the main map's pairs as the ATE compared them (ground truth and the
//                       Sim(3)-aligned estimate, camera positions, and the error); the header alone without it
//   OUT/saliency_keyframes/frame_<index>.jpg  with saliency on: a few keyframes, spread over the run, with their
//                       own frame's saliency map blended over them (listed in stats.json saliency.keyframe_overlays)
//   OUT/stats.json      format and format_version (kRunFormat), counts, tracking-time statistics (mean = total /
//                       frames, as the Attention-SLAM paper defines mean tracking time), mapping statistics, the
//                       entropy criterion's counts and beta and, with ground truth, the Sim(3) ATE
// Every output is written when the run ends, however it ends: at the last frame, on a stop request (Ctrl-C), or at
// an input error part-way (the error is returned after the files are written, so nothing computed is lost).
// Kill-safety: each file is written whole to a temporary sibling and renamed (io::WriteFileAtomic), so it is either
// absent or complete; stats.json is written last, and only when every other output was written, so its presence
// means this run's outputs are all there. A run removes the previous run's outputs from OUT when it starts (and
// fails there, before any frame, when OUT cannot be written), so a run killed part-way never leaves files of two
// runs side by side. A failed write (disk full, ...) is an error naming the file; the files written before it stay.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "kernels/common/status.h"
#include "runtime/slam/replay_pacer.h"
#include "runtime/slam/system.h"

namespace attslam::slam {

// stats.json's "format" and "format_version": what `attslam report` checks before reading a run. The version goes
// up when a file a reader relies on changes its meaning or loses a field (not when one gains a field).
inline constexpr const char* kRunFormat = "attslam-run";
inline constexpr int kRunFormatVersion = 1;

// --pin: the core of each thread (tracking: the caller's thread, for the run; mapping and saliency: the stage
// threads). Unset: where the OS puts it. Unpinned, the OS now and then runs the saliency stage or mapping on
// tracking's core and a tracked frame's ORB or matching takes 4x its time: tracked frames' p99 is 1.5 to 2.6x their
// median on two cores, 1.25 to 1.35x with tracking=0,mapping=1 in 5 of 6 runs (bench/baselines/latency_tail_epyc2.md).
struct ThreadPinning {
  std::optional<int> tracking;
  std::optional<int> mapping;
  std::optional<int> saliency;  // the saliency stage shares mapping's core unless given
  bool any() const { return tracking || mapping || saliency; }
};

// "tracking=0,mapping=1,saliency=1": any of the three, any order, each at most once, cores in [0, cores); "" is
// the two-core layout, tracking=0,mapping=1 (saliency with mapping). InvalidArgument naming the part otherwise.
Result<ThreadPinning> ParseThreadPinning(std::string_view spec, int cores);

struct RunOptions {
  std::filesystem::path sequence;                 // EuRoC ASL or TUM folder
  std::optional<std::filesystem::path> settings;  // ORB-SLAM2 settings: ORB options (and TUM intrinsics)
  std::filesystem::path out = "attslam_run";
  int threads = 1;
  ThreadPinning pin;
  std::int64_t max_frames = -1;  // < 0: all (per loop)
  // Plays the sequence (its first max_frames frames) this many times in a row, as one flight: loop k's stamps
  // are shifted by k times the loop's span plus one frame period, and so is the ground truth. For soak tests
  // (memory, map size and tracking time per loop: stats.json "loops").
  int loops = 1;
  std::uint64_t seed = 0;        // RANSAC of the initialisation
  SystemOptions system;          // tracking/mapping options (threads and seed above override)
  // Entropy.* from the command line: over the settings file's, which are over system.tracking.entropy.
  EntropySettings entropy;
  // --saliency and --saliency-floor, when given: over the settings file's Saliency.*, which are over
  // system.saliency and system.tracking.weights.floor.
  std::optional<saliency::SaliencySpec> saliency;
  std::optional<double> saliency_floor;
  // A frame whose image is missing, unreadable, truncated or of the wrong size. false: the run stops there with an
  // error naming the file (after writing the outputs): a dataset with a broken frame is not evaluated as if it were
  // whole. true: the frame is skipped with a warning, counted in stats.json ("frames_skipped"), and the run goes on,
  // as a live camera that drops a frame.
  bool skip_bad_frames = false;
  // Frames delivered at their stamps (replay_pacer.h) instead of as fast as tracking goes; dropped frames, queue
  // waits and end-to-end latency go into frames.csv and stats.json ("realtime").
  RealtimeOptions realtime;
  // Two threads: two-view initialisation on the second core (SystemOptions::init_on_second_core). Unset: on under
  // --realtime (where the worker attempts every frame), off otherwise.
  std::optional<bool> init_on_second_core;
  // Chrome trace-event JSON of every stage of every frame on every thread (core/trace.h), written at the end (also
  // after Ctrl-C); stats.json "trace" says how many events each thread recorded and lost to the ring's wrap-around.
  std::optional<std::filesystem::path> trace;
  std::size_t trace_capacity = trace::Recorder::kDefaultCapacity;  // events per thread
  // Receives each warning when it happens (a skipped frame); may be empty.
  std::function<void(const std::string&)> warn;
};

struct RunSummary {
  std::int64_t frames = 0;          // frames tracked (processed), skipped ones excluded
  std::int64_t frames_skipped = 0;  // bad frames skipped (skip_bad_frames)
  std::int64_t frames_dropped = 0;  // frames a realtime replay dropped (tracking was busy)
  std::int64_t tracked_frames = 0;
  std::int64_t initialized_at_frame = -1;
  double initialized_at_s = -1;  // seconds from the first frame
  double tracked_ratio_after_init = 0;
  int keyframes = 0;
  int map_points = 0;
  int resets = 0;
  int recoveries = 0;
  double mean_tracking_ms = 0;
  std::optional<double> ate_rmse_m;          // main map, Sim(3)
  std::optional<double> window_scale_ratio;  // main map: max / min scale of 10 s windows (eval/scale_drift.h)
  bool stopped = false;    // by the stop flag
  std::string stats_json;  // the stats.json content
};

using RunProgressFn = std::function<void(std::int64_t done, std::int64_t total)>;

// Runs SLAM over the sequence. `stop` (may be null) is polled between frames.
Result<RunSummary> RunSequence(const RunOptions& options, const std::atomic<bool>* stop = nullptr,
                               const RunProgressFn& progress = {});

}  // namespace attslam::slam
