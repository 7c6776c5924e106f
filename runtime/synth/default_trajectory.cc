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

SE3d DefaultCameraPose(double t, const DefaultTrajectoryOptions& o) {
  const double start = o.hand_held_s + o.still_s;
  if (t >= start || start <= 0) {
    // Take-off from rest: flight time tau(t') = t'^2 / (2 r) for t' < r, then t' - r / 2, so the velocity rises
    // from 0 to the flight's over r seconds and the pose is continuous (C1) at t' = 0 and t' = r.
    constexpr double kRamp = 2.0;
    const double tp = t - start;
    const double tau = start <= 0 ? t : tp < kRamp ? tp * tp / (2 * kRamp) : tp - kRamp / 2;
    return DefaultCameraPose(tau);
  }
  const SE3d origin = DefaultCameraPose(0.0);
  if (t >= o.hand_held_s) return origin;
  // The shake: sums of sinusoids at incommensurate frequencies, times an envelope sin^2 that is 0 with zero slope
  // at both ends of the hand-held part.
  const double e = std::pow(std::sin(kTwoPi * 0.5 * t / o.hand_held_s), 2);
  const Eigen::Vector3d dp(0.08 * std::sin(kTwoPi * 0.61 * t + 0.4) + 0.03 * std::sin(kTwoPi * 1.7 * t),
                           0.06 * std::sin(kTwoPi * 0.83 * t + 1.9) + 0.02 * std::sin(kTwoPi * 2.3 * t + 0.7),
                           0.05 * std::sin(kTwoPi * 0.47 * t + 2.6) + 0.02 * std::sin(kTwoPi * 1.9 * t + 1.3));
  const Eigen::Vector3d dw(0.04 * std::sin(kTwoPi * 0.71 * t + 0.2) + 0.01 * std::sin(kTwoPi * 2.1 * t),
                           0.05 * std::sin(kTwoPi * 0.53 * t + 1.1) + 0.01 * std::sin(kTwoPi * 1.6 * t + 0.5),
                           0.03 * std::sin(kTwoPi * 0.97 * t + 2.2));  // radians: up to ~3 degrees
  const Eigen::Matrix3d dR = dw.norm() > 1e-12 ? Eigen::AngleAxisd(e * dw.norm(), dw.normalized()).toRotationMatrix()
                                              : Eigen::Matrix3d::Identity();
  return SE3d(dR * origin.rotation(), origin.translation() + e * dp);
}

Trajectory DefaultTrajectory(const SE3d& T_b_c, const DefaultTrajectoryOptions& options) {
  Trajectory traj;
  traj.frame = "body";
  traj.source = "built-in default trajectory";
  const SE3d T_c_b = T_b_c.inverse();
  const double total_s = options.hand_held_s + options.still_s + options.duration_s;
  const auto n = static_cast<long long>(std::floor(total_s * options.rate_hz)) + 1;
  const double dt_ns = 1e9 / options.rate_hz;
  traj.poses.reserve(static_cast<std::size_t>(n));
  for (long long k = 0; k < n; ++k) {
    const auto offset_ns = static_cast<TimestampNs>(std::llround(static_cast<double>(k) * dt_ns));
    traj.poses.push_back({options.t0_ns + offset_ns, DefaultCameraPose(NsToSeconds(offset_ns), options) * T_c_b});
  }
  return traj;
}

}  // namespace attslam::synth
