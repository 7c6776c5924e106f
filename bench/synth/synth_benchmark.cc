// Rendering speed of the synthetic-sequence renderer at 752x480 (EuRoC cam0), without blur and with 10 ms of
// motion blur, on the built-in flight with procedural textures. Items/s = frames/s (the issue asks >= 20 without
// blur). Rendering only: PNG encoding is the writer's cost, reported by `attslam synth`.
#include <benchmark/benchmark.h>

#include "runtime/core/camera.h"
#include "runtime/synth/default_trajectory.h"
#include "runtime/synth/synthesize.h"

namespace {

using namespace attslam;
using namespace attslam::synth;

void BM_Render(benchmark::State& state, double blur_ms) {
  const CameraCalibration calib = EurocCam0Calibration();
  const Camera camera = Camera::Create(calib).value();
  const FramePlan plan = PlanFrames(DefaultTrajectory(calib.T_b_c), calib, 0.0, 60.0, blur_ms).value();
  std::vector<Eigen::Vector3d> positions;
  for (const auto& s : plan.T_w_c_samples) positions.push_back(s.front().translation());
  Scene scene = Scene::BuildRoom(positions, MakeTextures(std::nullopt, 1024, 1).value(), SceneOptions{}).value();
  Renderer renderer = Renderer::Create(camera, PhotometricOptions{}).value();
  cv::Mat image;
  std::size_t k = 0;
  for (auto _ : state) {
    renderer.Render(scene, plan.T_w_c_samples[k % plan.stamps.size()], 0.05 * k, k, &image);
    benchmark::DoNotOptimize(image.data);
    k += 7;  // walk through the flight
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["subposes"] = static_cast<double>(plan.T_w_c_samples.front().size());
}

BENCHMARK_CAPTURE(BM_Render, no_blur, 0.0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Render, blur_10ms, 10.0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
