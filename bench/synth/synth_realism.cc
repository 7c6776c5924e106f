// Full-length realism figures of synthetic sequences: for each EuRoC ground truth given, render every frame with
// photo textures and report how cv::ORB (1000 features) sees them: the fraction of frames with >= 800 keypoints
// and, on those, the coverage of an 8 x 6 grid. Also the rendering rate.
//
//   synth_realism TEXTURE_DIR GT.txt [GT.txt ...]
//   e.g. synth_realism ../shared/data/multiview/fountain-P11/images ../shared/data/euroc_gt/V1_01_easy.txt
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <vector>

#include "bench/bench_cli.h"
#include "runtime/core/camera.h"
#include "runtime/io/tum.h"
#include "runtime/synth/realism.h"
#include "runtime/synth/synthesize.h"

int main(int argc, char** argv) {
  using namespace attslam;
  using namespace attslam::synth;
  std::filesystem::path texture_dir;
  std::vector<std::filesystem::path> gt_files;
  CLI::App app("How cv::ORB sees full-length synthetic sequences: keypoint counts, grid coverage, rendering rate.",
               "synth_realism");
  app.add_option("TEXTURE_DIR", texture_dir, "photographs to texture the scene with")->required();
  app.add_option("GT", gt_files, "EuRoC body-frame ground truths (TUM), one sequence each")->required();
  if (const std::optional<int> exit_code = bench::ParseCommandLine(app, argc, argv)) return *exit_code;
  const CameraCalibration calib = EurocCam0Calibration();
  const Camera camera = Camera::Create(calib).value();
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  std::printf("%-28s %7s %9s %8s %8s %10s %10s %8s\n", "sequence", "frames", ">=800kp", "median", "min",
              "coverage", ">=80%cov", "fps");
  for (const std::filesystem::path& gt_file : gt_files) {
    Result<Trajectory> gt = io::ReadTumTrajectory(gt_file, "body");
    if (!gt.ok()) {
      std::fprintf(stderr, "%s\n", gt.status().ToString().c_str());
      return 1;
    }
    Result<FramePlan> plan = PlanFrames(*gt, calib, 0.0, std::nullopt, 0.0);
    if (!plan.ok()) {
      std::fprintf(stderr, "%s\n", plan.status().ToString().c_str());
      return 1;
    }
    std::vector<Eigen::Vector3d> positions;
    for (const auto& s : plan->T_w_c_samples) positions.push_back(s.front().translation());
    Result<std::vector<MipTexture>> textures = MakeTextures(texture_dir, 1024, 1);
    if (!textures.ok()) {
      std::fprintf(stderr, "%s\n", textures.status().ToString().c_str());
      return 1;
    }
    Result<Scene> scene = Scene::BuildRoom(positions, std::move(*textures), SceneOptions{});
    if (!scene.ok()) {
      std::fprintf(stderr, "%s\n", scene.status().ToString().c_str());
      return 1;
    }
    Renderer renderer = Renderer::Create(camera, PhotometricOptions{}).value();
    std::vector<OrbFrameStats> stats;
    cv::Mat image;
    double render_s = 0;
    for (std::size_t k = 0; k < plan->stamps.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      renderer.Render(*scene, plan->T_w_c_samples[k], 0.05 * static_cast<double>(k), k, &image);
      render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      stats.push_back(MeasureOrbFrame(*orb, image));
    }
    const OrbSequenceStats s = Summarise(stats, 800, 0.8);
    const std::string name = gt_file.stem().string();
    std::printf("%-28s %7d %8.1f%% %8.0f %8d %9.1f%% %9.1f%% %8.1f\n", name.c_str(), s.frames,
                100 * s.fraction_with_enough, s.median_keypoints, s.min_keypoints, 100 * s.mean_coverage_of_enough,
                100 * s.fraction_covered_of_enough, static_cast<double>(s.frames) / render_s);
    std::fflush(stdout);
  }
  return 0;
}
