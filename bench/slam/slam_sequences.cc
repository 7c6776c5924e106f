// Renders full-length synthetic sequences along real EuRoC trajectories (photo textures) and runs SLAM on each,
// synchronously (1 thread) and with tracking and mapping threads (2), then prints one table.
//
//   slam_sequences --gt-dir ../shared/data/euroc_gt --textures ../shared/data/multiview/fountain-P11/images
//                  --out out/slam_bench [--sequences V1_01_easy,V1_02_medium,...] [--threads 1,2]
//
// Sequences already rendered under OUT/<name>/sequence are reused (delete them to re-render). Each run writes its
// outputs to OUT/<name>/run_t<threads>/ (stats.json there holds every figure of the table).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/bench_cli.h"
#include "runtime/io/tum.h"
#include "runtime/slam/run.h"
#include "runtime/synth/synthesize.h"

namespace {

// Seconds from the first frame until the camera has moved 5 cm or turned 2 degrees: before that nothing can
// initialise (V1_01_easy stands still for its first ~5.5 s).
double MotionStartS(const std::filesystem::path& gt_cam) {
  auto t = attslam::io::ReadTumTrajectory(gt_cam, "camera");
  if (!t.ok() || t->poses.empty()) return 0.0;
  const auto& p0 = t->poses.front();
  for (const auto& p : t->poses) {
    const double moved = (p.T_w_x.translation() - p0.T_w_x.translation()).norm();
    const double turned = p.T_w_x.unit_quaternion().angularDistance(p0.T_w_x.unit_quaternion());
    if (moved > 0.05 || turned > 2.0 * 3.14159265358979 / 180.0) return attslam::NsToSeconds(p.t_ns - p0.t_ns);
  }
  return 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path gt_dir, textures, out = "out/slam_bench";
  std::vector<std::string> sequences = {"V1_01_easy", "V1_02_medium", "MH_01_easy", "MH_04_difficult",
                                        "V2_02_medium"};
  std::vector<int> threads = {1, 2};
  CLI::App app("Renders full-length synthetic sequences along EuRoC trajectories and runs SLAM on each.",
               "slam_sequences");
  app.add_option("--gt-dir", gt_dir, "EuRoC ground truths (NAME.txt) and cam0_sensor.yaml")->required();
  app.add_option("--textures", textures, "photographs to texture the scenes with")->required();
  app.add_option("--out", out, "output folder")->capture_default_str();
  app.add_option("--sequences", sequences, "comma-separated names of --gt-dir's trajectories")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--threads", threads, "comma-separated thread counts to run each sequence with")
      ->delimiter(',')
      ->check(CLI::Range(1, 2))
      ->capture_default_str();
  if (const std::optional<int> exit_code = attslam::bench::ParseCommandLine(app, argc, argv)) return *exit_code;

  std::printf("| sequence | threads | frames | init at s (after motion start) | tracked after init | resets | "
              "keyframes | map points | ATE RMSE m | mean ms | median ms | p90 ms | p99 ms | max ms | orb | matching | "
              "pose | kf decision | mapping on tracking thread |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  int failures = 0;
  for (const std::string& name : sequences) {
    const std::filesystem::path seq = out / name / "sequence";
    if (!std::filesystem::exists(seq / "mav0" / "cam0" / "data.csv")) {
      attslam::synth::SynthOptions so;
      so.trajectory = gt_dir / (name + ".txt");
      so.sensor = gt_dir / "cam0_sensor.yaml";
      so.textures = textures;
      so.out = seq;
      so.overwrite = true;
      std::fprintf(stderr, "rendering %s ...\n", name.c_str());
      auto r = attslam::synth::Synthesize(so);
      if (!r.ok()) {
        std::fprintf(stderr, "%s: %s\n", name.c_str(), r.status().ToString().c_str());
        ++failures;
        continue;
      }
    }
    for (const int t : threads) {
      attslam::slam::RunOptions ro;
      ro.sequence = seq;
      ro.out = out / name / ("run_t" + std::to_string(t));
      ro.threads = t;
      std::fprintf(stderr, "running %s with %d thread(s) ...\n", name.c_str(), t);
      auto r = attslam::slam::RunSequence(ro);
      if (!r.ok()) {
        std::fprintf(stderr, "%s: %s\n", name.c_str(), r.status().ToString().c_str());
        ++failures;
        continue;
      }
      const nlohmann::json j = nlohmann::json::parse(r->stats_json);
      const auto& tt = j["tracking_time_ms"];
      const auto& st = j["stage_time_ms"];
      const double ate = j.contains("ate") && j["ate"].contains("rmse_m") ? j["ate"]["rmse_m"].get<double>() : -1.0;
      std::printf(
          "| %s | %d | %lld | %.2f | %.1f %% | %d | %d | %d | %.4f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | "
          "%.2f | %.2f | %.3f | %.2f |\n",
          name.c_str(), t, static_cast<long long>(r->frames),
          j["initialized_at_s"].get<double>() - MotionStartS(seq / "groundtruth_cam0.txt"),
          100.0 * r->tracked_ratio_after_init, r->resets, r->keyframes, r->map_points, ate, tt["mean"].get<double>(),
          tt["median"].get<double>(), tt["p90"].get<double>(), tt["p99"].get<double>(), tt["max"].get<double>(),
          st["orb"]["mean"].get<double>(), st["matching"]["mean"].get<double>(),
          st["pose_optimization"]["mean"].get<double>(), st["keyframe_decision"]["mean"].get<double>(),
          st["mapping_on_tracking_thread"]["mean"].get<double>());
      std::fflush(stdout);
    }
  }
  return failures == 0 ? 0 : 1;
}
