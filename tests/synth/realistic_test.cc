// The parts of `attslam synth --realistic`: repeated textures, auto-exposure steps, the hand-held start.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "runtime/core/calibration.h"
#include "runtime/core/camera.h"
#include "runtime/synth/default_trajectory.h"
#include "runtime/synth/renderer.h"
#include "runtime/synth/texture.h"

namespace attslam::synth {
namespace {

// Mean absolute difference between the texture and itself shifted by (dx, dy) texels (wrapping).
double ShiftDifference(const cv::Mat& t, int dx, int dy) {
  double sum = 0;
  for (int y = 0; y < t.rows; ++y) {
    for (int x = 0; x < t.cols; ++x) {
      sum += std::abs(int(t.at<std::uint8_t>(y, x)) - int(t.at<std::uint8_t>((y + dy) % t.rows, (x + dx) % t.cols)));
    }
  }
  return sum / (t.rows * t.cols);
}

TEST(RepeatedTexture, EveryUnitHasTwinsAPeriodAwayAndTheTextureTiles) {
  constexpr int kSize = 256, kUnits = 8, kUnit = kSize / kUnits;  // 32-texel tiles
  for (const RepeatedPattern p : {RepeatedPattern::kBricks, RepeatedPattern::kTiles, RepeatedPattern::kPanels}) {
    const cv::Mat t = GenerateRepeatedTexture(kSize, p, kUnits, 3);
    ASSERT_EQ(t.type(), CV_8UC1);
    ASSERT_EQ(t.rows, kSize);
    ASSERT_EQ(t.cols, kSize);
    // A unit away along a row the texture repeats up to the grain (a few grey levels); half a unit away it does
    // not: the twins are a period apart, not everywhere.
    const double twin = ShiftDifference(t, kUnit, 0);
    const double off = ShiftDifference(t, kUnit / 2 + 3, 0);
    EXPECT_LT(twin, 4.0) << static_cast<int>(p);
    EXPECT_GT(off, 3 * twin) << static_cast<int>(p);
    // Vertically every kUnit texels: two rows of bricks (each shifted by half a brick) or of panels (kUnit / 2
    // high), one row of tiles.
    EXPECT_LT(ShiftDifference(t, 0, kUnit), 4.0) << static_cast<int>(p);
    // Not flat: a texture FAST can find corners on.
    cv::Scalar mean, stddev;
    cv::meanStdDev(t, mean, stddev);
    EXPECT_GT(stddev[0], 20.0) << static_cast<int>(p);
  }
  // Deterministic for a seed, different for another.
  EXPECT_EQ(cv::norm(GenerateRepeatedTexture(kSize, RepeatedPattern::kBricks, kUnits, 3),
                     GenerateRepeatedTexture(kSize, RepeatedPattern::kBricks, kUnits, 3), cv::NORM_INF),
            0.0);
  EXPECT_GT(cv::norm(GenerateRepeatedTexture(kSize, RepeatedPattern::kBricks, kUnits, 3),
                     GenerateRepeatedTexture(kSize, RepeatedPattern::kBricks, kUnits, 4), cv::NORM_L1),
            0.0);
}

TEST(ExposureSteps, JumpWithinTheAmplitudeEaseInAndRepeatForASeed) {
  const Result<Camera> created = Camera::Create(EurocCam0Calibration());
  ASSERT_TRUE(created.ok());
  const Camera& camera = *created;
  PhotometricOptions o;
  o.brightness_amplitude = 0;  // the steps alone
  o.exposure_step_amplitude = 0.25;
  o.exposure_step_s = 6;
  o.seed = 9;
  Result<Renderer> r = Renderer::Create(camera, o);
  ASSERT_TRUE(r.ok());
  double previous = r->ExposureGain(0);
  EXPECT_DOUBLE_EQ(previous, 1.0);
  for (int i = 1; i < 6000; ++i) {
    const double g = r->ExposureGain(0.01 * i);
    // Each step multiplies by at most 1.25 (or divides), eased over 0.3 s: never a jump between frames.
    EXPECT_LT(std::abs(std::log(g / previous)), std::log(1.25) * 0.1) << 0.01 * i;
    previous = g;
  }
  // Segment k of 6 s holds one step, at 1.2 to 4.8 s into it, eased in by 5.1 s: quiet in its first second,
  // different by its end, within 1.25x either way of its start.
  for (int k = 0; k < 10; ++k) {
    const double a = r->ExposureGain(6.0 * k + 0.1), b = r->ExposureGain(6.0 * k + 1.1);
    const double c = r->ExposureGain(6.0 * k + 5.5);
    EXPECT_DOUBLE_EQ(a, b) << k;
    EXPECT_NE(c, a) << k;
    EXPECT_LE(std::abs(std::log(c / a)), std::log(1.25) + 1e-12) << k;
  }
  EXPECT_NE(r->ExposureGain(30.0), 1.0);
  Result<Renderer> again = Renderer::Create(camera, o);
  EXPECT_DOUBLE_EQ(again->ExposureGain(37.3), r->ExposureGain(37.3));
  o.exposure_step_amplitude = 1.0;
  EXPECT_FALSE(Renderer::Create(camera, o).ok());
}

TEST(HandHeldStart, ShakesThenStandsStillThenTakesOffSmoothly) {
  DefaultTrajectoryOptions o;
  o.hand_held_s = 5;
  o.still_s = 4;
  const SE3d origin = DefaultCameraPose(0.0);
  // Starts and ends the shake at the flight's first pose.
  EXPECT_LT((DefaultCameraPose(0.0, o).translation() - origin.translation()).norm(), 1e-12);
  EXPECT_LT((DefaultCameraPose(5.0, o).translation() - origin.translation()).norm(), 1e-9);
  // Shaken: centimetres of motion and degrees of turn in the middle.
  double max_move = 0, max_turn = 0;
  for (double t = 0; t < 5; t += 0.05) {
    const SE3d T = DefaultCameraPose(t, o);
    max_move = std::max(max_move, (T.translation() - origin.translation()).norm());
    max_turn = std::max(max_turn, Eigen::AngleAxisd(T.unit_quaternion() * origin.unit_quaternion().inverse()).angle());
  }
  EXPECT_GT(max_move, 0.05);
  EXPECT_LT(max_move, 0.3);
  EXPECT_GT(max_turn, 0.02);
  EXPECT_LT(max_turn, 0.12);
  // Still: exactly the first pose.
  for (double t = 5.0; t <= 9.0; t += 0.5) {
    EXPECT_EQ(DefaultCameraPose(t, o).translation(), origin.translation()) << t;
  }
  // Take-off from rest: the first 10 ms move much less than 10 ms of the flight at full speed, and the pose
  // is continuous; 2 s in, the flight runs at its own speed, one second behind its own clock.
  const double early = (DefaultCameraPose(9.01, o).translation() - origin.translation()).norm();
  const double full = (DefaultCameraPose(0.01).translation() - origin.translation()).norm();
  EXPECT_LT(early, 0.05 * full);
  EXPECT_LT((DefaultCameraPose(12.0, o).translation() - DefaultCameraPose(2.0).translation()).norm(), 1e-12);
  // The whole trajectory: hand-held + still + flight seconds at 200 Hz.
  const Trajectory traj =
      DefaultTrajectory(SE3d(), DefaultTrajectoryOptions{.duration_s = 10, .hand_held_s = 5, .still_s = 4});
  EXPECT_EQ(traj.size(), static_cast<std::size_t>(19 * 200 + 1));
}

}  // namespace
}  // namespace attslam::synth
