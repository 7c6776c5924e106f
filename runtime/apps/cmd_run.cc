// `attslam run`: monocular SLAM over a sequence folder (runtime/slam/run.h), or over the built-in synthetic
// sequence when no folder is given.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "kernels/common/format.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/apps/model_files.h"
#include "runtime/slam/run.h"
#include "runtime/synth/synthesize.h"

namespace attslam::cli {

namespace {

// Ctrl-C without a global: SIGINT and SIGTERM are blocked in this thread (and so in every thread started after
// it, the mapping stage included) and a watcher thread takes them with sigwait, then raises the run's stop flag.
// The destructor wakes the watcher with SIGUSR1, which it also waits for.
class StopOnSignal {
 public:
  StopOnSignal() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    sigaddset(&set_, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &set_, &previous_);
    watcher_ = std::thread([this] {
      int signal = 0;
      while (sigwait(&set_, &signal) == 0) {
        if (signal == SIGUSR1) return;
        if (!stop_.exchange(true)) {
          std::fprintf(stderr, "\nattslam run: stopping after this frame (%s); outputs will be written\n",
                       signal == SIGINT ? "Ctrl-C" : "SIGTERM");
        }
      }
    });
  }
  ~StopOnSignal() {
    pthread_kill(watcher_.native_handle(), SIGUSR1);
    watcher_.join();
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  const std::atomic<bool>* flag() const { return &stop_; }

 private:
  sigset_t set_{}, previous_{};
  std::atomic<bool> stop_{false};
  std::thread watcher_;
};

}  // namespace

CommandText RunCommandText() {
  CommandText t;
  t.name = "run";
  t.summary = "run monocular SLAM over a sequence (or the built-in synthetic one)";
  t.usage =
      "attslam run [SEQUENCE_DIR] [--config settings.yaml] [--out DIR] [--threads 1|2] [--max-frames N] "
      "[--seed N] [--saliency SOURCE] [--saliency-floor B] [--entropy off|veto|trigger|both] [--entropy-threshold X] "
      "[--skip-bad-frames] [--loop N] [--realtime [--rate X] [--realtime-policy drop|queue:N]]";
  t.description =
      "Tracks every frame of a EuRoC ASL (mav0/cam0) or TUM RGB-D folder and maps it: ORB features, two-view\n"
      "initialisation, motion-model / reference-keyframe / local-map tracking, local mapping with weighted local\n"
      "BA. Without SEQUENCE_DIR it renders the built-in synthetic flight into OUT/sequence first and runs on it\n"
      "(attslam synth --realistic: repeated textures, exposure steps, blur, noise, a hand-held start).\n"
      "Writes OUT/trajectory.txt (TUM, camera frame, every tracked frame), OUT/keyframes.txt, OUT/frames.csv\n"
      "(per-frame state, stage times, pose entropy H and entropy ratio alpha; while initialising the step, its\n"
      "reference frame, matches, two-view parallax, S_H/(S_H+S_F) and why the solve failed; under --realtime\n"
      "the frames dropped before it, its queue wait and latency), OUT/keyframe_entropy.csv (each\n"
      "keyframe's pose covariance log-determinant and entropy), OUT/ate.csv (with ground truth: the pairs the\n"
      "ATE compared, the estimate aligned), OUT/saliency_keyframes/*.jpg (with saliency: a few keyframes'\n"
      "maps over their images) and OUT/stats.json (counts, tracking-time statistics, the entropy criterion's\n"
      "counts and beta, and the Sim(3) ATE when the sequence has ground truth). `attslam report OUT` makes\n"
      "an HTML page of them.\n"
      "--entropy veto (Attention-SLAM) blocks keyframes whose entropy ratio is above the threshold; trigger adds\n"
      "them below it; both; off (default) is ORB-SLAM's rules alone. A settings file may set Entropy.mode and\n"
      "Entropy.threshold; the flags win. --threads 1 is synchronous and deterministic; --threads 2 runs\n"
      "mapping on its own thread. Ctrl-C stops after the current frame and still writes everything.\n"
      "A frame that cannot be read stops the run with an error naming its file (exit 1, outputs written), or is\n"
      "skipped with a warning under --skip-bad-frames. Each output is written whole or not at all, stats.json last:\n"
      "a folder with stats.json holds one complete run.\n"
      "--realtime delivers each frame at its timestamp (x --rate) as a camera would, instead of as fast as\n"
      "tracking goes; a frame arriving while tracking is busy waits in a queue (--realtime-policy queue:N) or,\n"
      "by default, only the newest waits and older ones are dropped (drop, ORB-SLAM's live behaviour); drops,\n"
      "queue waits and end-to-end latency go into frames.csv and stats.json \"realtime\".";
  return t;
}

int RunRun(const std::vector<std::string>& argv) {
  const CommandText text = RunCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  slam::RunOptions o;
  o.threads = 2;
  long long seed = 0;
  bool json = false;
  app.add_option("SEQUENCE_DIR", o.sequence, "EuRoC ASL or TUM RGB-D folder; the built-in sequence when absent")
      ->type_name("");
  app.add_option("--config", o.settings, "ORB-SLAM2 settings file (ORB options; the intrinsics of a TUM folder)")
      ->type_name("YAML");
  app.add_option("--out", o.out, "output folder")->type_name("DIR")->capture_default_str();
  app.add_option("--threads", o.threads, "1: synchronous, 2: tracking and mapping threads")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  std::string pin_spec;
  app.add_option("--pin", pin_spec,
                 "pin threads to cores: tracking=0,mapping=1[,saliency=1] (saliency follows mapping unless given); "
                 "--pin alone: tracking=0,mapping=1. Steadier tracking times on two cores")
      ->type_name("[THREAD=CORE,...]")
      ->expected(0, 1);
  app.add_option("--max-frames", o.max_frames, "stop after N frames (per loop)")
      ->type_name("N")
      ->check(ExpectInteger());
  app.add_option("--loop", o.loops,
                 "play the sequence N times in a row as one flight, stamps continuing (soak test; stats.json "
                 "\"loops\": memory, map size and tracking time per loop)")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_option("--seed", seed, "seed of the initialisation's RANSAC (and of the built-in sequence)")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  std::string saliency_name = "none";
  o.system.model_dir = DefaultModelDir();
  app.add_option("--saliency", saliency_name,
                 "saliency source of the keypoint weights: none (ORB-SLAM baseline), salnavnet, salnavnet-f32, "
                 "centre, spectral or maps:DIR (Attention-SLAM). With --threads 2 the maps are computed beside mapping "
                 "on the second core; with --threads 1 before each frame [default: Saliency.source of --config, "
                 "else none]")
      ->type_name("SOURCE");
  saliency::WeightOptions floor_flag = o.system.tracking.weights;
  app.add_option("--saliency-floor", floor_flag.floor,
                 "b in the weight w = (p + b) / 255, 0..255 [default: Saliency.floor of --config, else 64]")
      ->type_name("B")
      ->check(ExpectNumber());
  app.add_option("--model-dir", o.system.model_dir, "folder of salnavnet_lite_{int8,f32}.safetensors")
      ->type_name("DIR")
      ->capture_default_str();
  std::string entropy_mode;
  double entropy_threshold = EntropyKeyFrameOptions{}.threshold;
  std::string init_thread = "auto";
  app.add_option("--entropy", entropy_mode,
                 "entropy-ratio keyframes: off (ORB-SLAM's rules), veto (Attention-SLAM: no keyframe while alpha > "
                 "the threshold), trigger (a keyframe when alpha < it), both [default: off, or Entropy.mode]")
      ->type_name("MODE");
  app.add_option("--entropy-threshold", entropy_threshold,
                 "threshold on alpha = H(current) / H(first frame after the keyframe) [default: 0.9, or "
                 "Entropy.threshold]")
      ->type_name("X")
      ->check(ExpectNumber());
  app.add_flag("--skip-bad-frames", o.skip_bad_frames,
               "skip a frame whose image is missing, unreadable or of the wrong size, with a warning (counted in "
               "stats.json), instead of stopping the run there with an error");
  app.add_option("--init-thread", init_thread,
                 "with --threads 2, where the two-view initialisation attempts run: tracking (inline, 5 to 20 ms a "
                 "frame while the camera moves before a map exists), second-core (a worker beside mapping: the "
                 "tracking thread only hands frames over), auto (second-core under --realtime, else tracking)")
      ->type_name("WHERE")
      ->check(CLI::IsMember({"auto", "tracking", "second-core"}))
      ->capture_default_str();
  app.add_flag("--realtime", o.realtime.enabled,
               "deliver the frames at their timestamps (a camera's rate) instead of as fast as tracking goes");
  app.add_option("--rate", o.realtime.rate, "replay speed of --realtime: 2 is twice the recorded rate")
      ->type_name("X")
      ->check(ExpectNumber())
      ->capture_default_str();
  std::string realtime_policy = "drop";
  app.add_option("--realtime-policy", realtime_policy,
                 "a frame arriving while tracking is busy: drop (only the newest waits) or queue:N (the N newest "
                 "wait)")
      ->type_name("POLICY")
      ->capture_default_str();
  app.add_option("--trace", o.trace,
                 "write a Chrome trace-event JSON of every stage of every frame, one track per thread (open it in "
                 "ui.perfetto.dev or chrome://tracing)")
      ->type_name("FILE.json");
  long long trace_capacity = static_cast<long long>(o.trace_capacity);
  app.add_option("--trace-capacity", trace_capacity,
                 "events kept per thread by --trace (a ring: the oldest go first), 136 bytes each")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_flag("--json", json, "print stats.json instead of the summary");
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;
  if (init_thread != "auto") o.init_on_second_core = init_thread == "second-core";
  Result<saliency::SaliencySpec> saliency_spec = saliency::SaliencySpec::Parse(saliency_name);
  if (!saliency_spec.ok()) {
    PrintError("run", saliency_spec.status().WithContext("--saliency"));
    return kExitUsage;
  }
  if (app.count("--saliency") > 0) o.saliency = *saliency_spec;
  if (Status st = floor_flag.Validate(); !st.ok()) {
    PrintError("run", Status::InvalidArgument("--saliency-floor: " + st.message()));
    return kExitUsage;
  }
  if (app.count("--saliency-floor") > 0) o.saliency_floor = floor_flag.floor;
  if (app.count("--entropy") > 0) {
    o.entropy.mode = ParseEntropyMode(entropy_mode);
    if (!o.entropy.mode) {
      PrintError("run",
                 Status::InvalidArgument("--entropy: expected off, veto, trigger or both, got '" + entropy_mode + "'"));
      return kExitUsage;
    }
  }
  if (app.count("--entropy-threshold") > 0) {
    o.entropy.threshold = entropy_threshold;
    EntropyKeyFrameOptions check;
    o.entropy.ApplyTo(&check);
    if (Status st = check.Validate(); !st.ok()) {
      PrintError("run", Status::InvalidArgument("--entropy-threshold: " + st.message()));
      return kExitUsage;
    }
  }
  if (app.count("--pin") > 0) {
    const unsigned hardware = std::thread::hardware_concurrency();
    Result<slam::ThreadPinning> pin = slam::ParseThreadPinning(pin_spec, hardware > 0 ? static_cast<int>(hardware) : 1);
    if (!pin.ok()) {
      // CLI11 lets `--pin` take the next word: `run --pin SEQUENCE_DIR` lands here with the folder as the spec.
      const std::string hint = pin_spec.find('=') == std::string::npos
                                   ? " (--pin takes the next word as its value: put it after SEQUENCE_DIR, or write "
                                     "--pin=tracking=0,mapping=1)"
                                   : "";
      PrintError("run", Status::InvalidArgument(pin.status().message() + hint).WithContext("--pin"));
      return kExitUsage;
    }
    o.pin = *pin;
  }
  if (app.count("--trace-capacity") > 0 && !o.trace) {
    PrintError("run", Status::InvalidArgument("--trace-capacity needs --trace"));
    return kExitUsage;
  }
  if (trace_capacity < 1024 || trace_capacity > (1LL << 24)) {
    PrintError("run", Status::InvalidArgument("--trace-capacity: expected 1024 to 16777216 events, got " +
                                              std::to_string(trace_capacity)));
    return kExitUsage;
  }
  o.trace_capacity = static_cast<std::size_t>(trace_capacity);
  if ((app.count("--rate") > 0 || app.count("--realtime-policy") > 0) && !o.realtime.enabled) {
    PrintError("run", Status::InvalidArgument("--rate and --realtime-policy need --realtime"));
    return kExitUsage;
  }
  if (Result<int> depth = slam::ParseRealtimePolicy(realtime_policy); depth.ok()) {
    o.realtime.queue_depth = *depth;
  } else {
    PrintError("run", depth.status().WithContext("--realtime-policy"));
    return kExitUsage;
  }
  if (!(o.realtime.rate > 0 && std::isfinite(o.realtime.rate))) {
    PrintError("run", Status::InvalidArgument("--rate: must be > 0, got " + MessageNumber(o.realtime.rate)));
    return kExitUsage;
  }
  if (o.threads != 1 && o.threads != 2) {
    PrintError("run", Status::InvalidArgument("--threads: expected 1 or 2, got " + std::to_string(o.threads)));
    return kExitUsage;
  }
  if (o.loops < 1) {
    PrintError("run", Status::InvalidArgument("--loop: expected at least 1, got " + std::to_string(o.loops)));
    return kExitUsage;
  }
  if (seed < 0) {
    PrintError("run", Status::InvalidArgument("--seed: must be >= 0"));
    return kExitUsage;
  }
  o.seed = static_cast<std::uint64_t>(seed);

  StopOnSignal stop;
  if (o.sequence.empty()) {
    synth::SynthOptions so;
    so.out = o.out / "sequence";
    so.overwrite = true;
    so.seed = o.seed + 1;
    // The realistic flight: repeated textures, exposure steps, motion blur, noise, a hand-held start.
    synth::UseRealistic(&so);
    if (o.max_frames >= 0) so.duration_s = static_cast<double>(o.max_frames) / 20.0 + 0.05;
    std::unique_ptr<ProgressBar> bar;
    Result<synth::SynthResult> r = synth::Synthesize(so, [&](std::size_t done, std::size_t total) {
      if (!bar) bar = std::make_unique<ProgressBar>("rendering the built-in sequence", static_cast<long long>(total));
      bar->Update(static_cast<long long>(done));
    });
    if (bar) bar->Finish();
    if (!r.ok()) {
      PrintError("run", r.status());
      return kExitFailure;
    }
    o.sequence = so.out;
  }

  std::unique_ptr<ProgressBar> bar;
  o.warn = [&bar](const std::string& message) {
    if (bar) bar->Interrupt();
    std::fprintf(stderr, "attslam run: warning: %s\n", message.c_str());
  };
  Result<slam::RunSummary> r = slam::RunSequence(o, stop.flag(), [&](std::int64_t done, std::int64_t total) {
    if (!bar) bar = std::make_unique<ProgressBar>("tracking", total);
    bar->Update(done);
  });
  if (bar) bar->Finish();
  if (!r.ok()) {
    PrintError("run", r.status());
    return kExitFailure;
  }
  if (json) {
    std::printf("%s\n", r->stats_json.c_str());
  } else {
    if (r->initialized_at_frame >= 0) {
      std::printf("frames %lld, tracked %lld (%.1f %% after initialisation at frame %lld, %.2f s)\n",
                  static_cast<long long>(r->frames), static_cast<long long>(r->tracked_frames),
                  100.0 * r->tracked_ratio_after_init, static_cast<long long>(r->initialized_at_frame),
                  r->initialized_at_s);
    } else {
      std::printf("frames %lld: never initialised (a monocular camera must translate to see depth)\n",
                  static_cast<long long>(r->frames));
    }
    if (o.realtime.enabled) {
      std::printf("realtime replay at %gx, %s: %lld frames dropped\n", o.realtime.rate, o.realtime.PolicyName().c_str(),
                  static_cast<long long>(r->frames_dropped));
    }
    std::printf("keyframes %d, map points %d, resets %d, recoveries %d\n", r->keyframes, r->map_points, r->resets,
                r->recoveries);
    std::printf("mean tracking time %.2f ms/frame (%d thread%s)\n", r->mean_tracking_ms, o.threads,
                o.threads == 1 ? ", mapping inline" : "s");
    if (r->ate_rmse_m) std::printf("ATE RMSE (Sim(3), camera frame) %.4f m\n", *r->ate_rmse_m);
    if (r->window_scale_ratio) {
      std::printf("scale drift (max / min scale of 10 s windows) %.3f\n", *r->window_scale_ratio);
    }
    std::printf("outputs in %s\n", o.out.string().c_str());
  }
  constexpr int kExitInterrupted = 130;  // the shell convention for a run ended by SIGINT
  return r->stopped ? kExitInterrupted : kExitOk;
}

}  // namespace attslam::cli
