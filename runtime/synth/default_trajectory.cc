#include "runtime/synth/default_trajectory.h"

#include <cmath>

namespace attslam::synth {
namespace {
constexpr double kTwoPi = 6.283185307179586;
}

SE3d DefaultCameraPose(double t) {
  const Eigen::Vector3d p(1.6 * std::sin(kTwoPi * t / 31 + 0.3) + 0.4 * std::sin(kTwoPi * t / 7.3),
                          1.2 * std::sin(kTwoPi * t / 23 + 1.1) + 0.3 * std::cos(kTwoPi * t / 5.9),
                          1.3 + 0.3 * std::sin(kTwoPi * t / 13 + 0.5));
  const double yaw = 0.9 * std::sin(kTwoPi * t / 40) + 0.2 * std::sin(kTwoPi * t / 9);
  const double pitch = 0.1 + 0.08 * std::sin(kTwoPi * t / 11);  // positive: looking slightly down
  const double roll = 0.05 * std::sin(kTwoPi * t / 7);
  // Camera axes (z forward, x right, y down) from the viewing direction and the world's up (+z).
  const Eigen::Vector3d forward(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), -std::sin(pitch));
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d R_w_c;
  R_w_c << right, down, forward;
  R_w_c = R_w_c * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return SE3d(R_w_c, p);
}

Trajectory DefaultTrajectory(const SE3d& T_b_c, const DefaultTrajectoryOptions& options) {
  Trajectory traj;
  traj.frame = "body";
  traj.source = "built-in default trajectory";
  const SE3d T_c_b = T_b_c.inverse();
  const auto n = static_cast<long long>(std::floor(options.duration_s * options.rate_hz)) + 1;
  const double dt_ns = 1e9 / options.rate_hz;
  traj.poses.reserve(static_cast<std::size_t>(n));
  for (long long k = 0; k < n; ++k) {
    const auto offset_ns = static_cast<TimestampNs>(std::llround(static_cast<double>(k) * dt_ns));
    traj.poses.push_back({options.t0_ns + offset_ns, DefaultCameraPose(NsToSeconds(offset_ns)) * T_c_b});
  }
  return traj;
}

}  // namespace attslam::synth
