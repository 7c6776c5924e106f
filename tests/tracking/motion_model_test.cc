// MotionModel: ORB-SLAM's constant velocity, V = T_c_w(k) T_c_w(k-1)^-1 and T_c_w(k+1) ~ V T_c_w(k), checked on
// poses whose products are known in closed form.
#include "runtime/tracking/motion_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "runtime/core/lie.h"

namespace attslam::tracking {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// T_c_w of a camera centred at c, turned by yaw about the world y axis: R_w_c = Ry(yaw), so T_c_w = (R^T, -R^T c).
SE3d Camera(const Eigen::Vector3d& c, double yaw) {
  const Eigen::Matrix3d R_w_c = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return SE3d(R_w_c.transpose(), -R_w_c.transpose() * c);
}

Eigen::Vector3d Centre(const SE3d& T_c_w) { return T_c_w.inverse().translation(); }

TEST(MotionModel, StartsInvalid) {
  const MotionModel m;
  EXPECT_FALSE(m.valid());
}

TEST(MotionModel, ATranslationRepeatsItself) {
  // Centres 0, then (0.1, 0, 0.02): identity rotations, so V is the translation -(0.1, 0, 0.02) and the next
  // centre is predicted at (0.2, 0, 0.04).
  MotionModel m;
  const SE3d T0 = Camera({0, 0, 0}, 0), T1 = Camera({0.1, 0, 0.02}, 0);
  m.Update(T1, T0);
  ASSERT_TRUE(m.valid());
  EXPECT_NEAR((m.velocity().translation() - Eigen::Vector3d(-0.1, 0, -0.02)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(m.velocity().unit_quaternion().angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-15);
  const SE3d T2 = m.Predict(T1);
  EXPECT_NEAR((Centre(T2) - Eigen::Vector3d(0.2, 0, 0.04)).norm(), 0.0, 1e-15);
}

TEST(MotionModel, ATurnWhileMovingRepeatsInTheCameraFrame) {
  // The camera turns 2 degrees per frame and steps 0.1 forward along its own optical axis: centres (0,0,0),
  // then (0.1 sin 2deg, 0, 0.1 cos 2deg). Constant velocity in the camera frame predicts a yaw of 4 degrees and
  // the centre one more 0.1 step along the new axis (yaw 4 deg): c2 = c1 + 0.1 (sin 4deg, 0, cos 4deg).
  MotionModel m;
  const Eigen::Vector3d c1 = 0.1 * Eigen::Vector3d(std::sin(2 * kDeg), 0, std::cos(2 * kDeg));
  const SE3d T0 = Camera({0, 0, 0}, 0), T1 = Camera(c1, 2 * kDeg);
  m.Update(T1, T0);
  const SE3d T2 = m.Predict(T1);
  const Eigen::Vector3d c2 = c1 + 0.1 * Eigen::Vector3d(std::sin(4 * kDeg), 0, std::cos(4 * kDeg));
  EXPECT_NEAR((Centre(T2) - c2).norm(), 0.0, 1e-12);
  EXPECT_NEAR(T2.unit_quaternion().angularDistance(Camera(c2, 4 * kDeg).unit_quaternion()), 0.0, 1e-12);
  // The velocity itself: a 2 degree turn.
  EXPECT_NEAR(m.velocity().unit_quaternion().angularDistance(Eigen::Quaterniond::Identity()), 2 * kDeg, 1e-12);
}

TEST(MotionModel, InvalidateThenUpdateAgain) {
  MotionModel m;
  m.Update(Camera({0.1, 0, 0}, 0), Camera({0, 0, 0}, 0));
  m.Invalidate();
  EXPECT_FALSE(m.valid());
  // A new update replaces the old velocity entirely.
  m.Update(Camera({0, 0.5, 0}, 0), Camera({0, 0.2, 0}, 0));
  EXPECT_TRUE(m.valid());
  EXPECT_NEAR((m.velocity().translation() - Eigen::Vector3d(0, -0.3, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((Centre(m.Predict(Camera({0, 0.5, 0}, 0))) - Eigen::Vector3d(0, 0.8, 0)).norm(), 0.0, 1e-15);
}

TEST(MotionModel, UpdateOverSpreadsAMotionOverTheFramesItTook) {
  // Keyframe 2 at T0, the first frame tracked after the init worker's map 4 frames later at T4: the velocity
  // applied 4 times from T0 gives T4, and once more the prediction for frame 5.
  const SE3d T0 = Camera({0, 0, 0}, 0), T4 = Camera({0.2, 0.04, 0.1}, 8 * kDeg);
  MotionModel m;
  m.UpdateOver(T4, T0, 4);
  EXPECT_TRUE(m.valid());
  SE3d T = T0;
  for (int k = 0; k < 4; ++k) T = m.Predict(T);
  EXPECT_NEAR((T.matrix() - T4.matrix()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(m.velocity().unit_quaternion().angularDistance(Eigen::Quaterniond::Identity()), 2 * kDeg, 1e-12);
  // One frame: the plain update.
  MotionModel one, plain;
  one.UpdateOver(T4, T0, 1);
  plain.Update(T4, T0);
  EXPECT_EQ(one.velocity().matrix(), plain.velocity().matrix());
}

}  // namespace
}  // namespace attslam::tracking
