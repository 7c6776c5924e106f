// A sequence rendered along the real V1_01_easy flight with photo textures behaves like EuRoC for ORB: cv::ORB
// (1000 features) finds >= 800 keypoints on >= 95% of frames, spread over >= 80% of an 8 x 6 grid. Every 10th
// frame here (the full-length figures come from bench/synth).
#include <gtest/gtest.h>

#include <cstdio>

#include "runtime/core/camera.h"
#include "runtime/io/tum.h"
#include "runtime/synth/realism.h"
#include "runtime/synth/synthesize.h"
#include "tests/support/test_data.h"

namespace attslam::synth {
namespace {

TEST(SynthRealism, V1_01WithPhotoTexturesIsOrbFriendly) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt_path, "euroc_gt/V1_01_easy.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(photos, "multiview/fountain-P11/images");
  const CameraCalibration calib = EurocCam0Calibration();
  const Camera camera = Camera::Create(calib).value();
  Result<Trajectory> gt = io::ReadTumTrajectory(gt_path, "body");
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  Result<FramePlan> plan = PlanFrames(*gt, calib, 0.0, std::nullopt, 0.0);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  std::vector<Eigen::Vector3d> positions;
  for (const auto& s : plan->T_w_c_samples) positions.push_back(s.front().translation());
  Result<std::vector<MipTexture>> textures = MakeTextures(photos, 1024, 1);
  ASSERT_TRUE(textures.ok()) << textures.status().ToString();
  Result<Scene> scene = Scene::BuildRoom(positions, std::move(*textures), SceneOptions{});
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  Renderer renderer = Renderer::Create(camera, PhotometricOptions{}).value();

  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  std::vector<OrbFrameStats> stats;
  cv::Mat image;
  for (std::size_t k = 0; k < plan->stamps.size(); k += 10) {
    renderer.Render(*scene, plan->T_w_c_samples[k], 0.05 * static_cast<double>(k), k, &image);
    stats.push_back(MeasureOrbFrame(*orb, image));
  }
  const OrbSequenceStats s = Summarise(stats, 800, 0.8);
  std::printf("V1_01 synthetic, every 10th of %zu frames: %d frames, %.1f%% with >= 800 keypoints (median %.0f, min %d);"
              " on those, mean 8x6 coverage %.1f%%, %.1f%% of them cover >= 80%%\n",
              plan->stamps.size(), s.frames, 100 * s.fraction_with_enough, s.median_keypoints, s.min_keypoints,
              100 * s.mean_coverage_of_enough, 100 * s.fraction_covered_of_enough);
  EXPECT_GE(s.fraction_with_enough, 0.95);
  EXPECT_GE(s.fraction_covered_of_enough, 0.95);
  EXPECT_GE(s.mean_coverage_of_enough, 0.8);
}

}  // namespace
}  // namespace attslam::synth
