// Small synthetic trajectories for the eval tests.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "runtime/core/lie.h"
#include "runtime/core/trajectory.h"

namespace attslam::eval::testing {

// A trajectory with the given stamps (ns) and identity poses.
inline Trajectory StampsOnly(const std::vector<TimestampNs>& stamps, std::string source = "mem") {
  Trajectory t;
  t.source = std::move(source);
  for (TimestampNs s : stamps) t.poses.push_back({s, SE3d()});
  return t;
}

// A smooth non-planar 3D path (a helix with a wobble) with rotations turning along it; pose k at t = k * dt_ns.
inline Trajectory Helix(int n, TimestampNs dt_ns = 50'000'000, TimestampNs t0_ns = 1'000'000'000) {
  Trajectory t;
  t.source = "helix";
  t.frame = "body";
  for (int k = 0; k < n; ++k) {
    const double a = 0.1 * k;
    const Eigen::Vector3d p(3.0 * std::cos(a), 2.0 * std::sin(a), 0.2 * k + 0.5 * std::sin(3 * a));
    const Eigen::Quaterniond q = ExpSO3(Eigen::Vector3d(0.1 * std::sin(a), 0.2 * std::cos(0.5 * a), a));
    t.poses.push_back({t0_ns + k * dt_ns, SE3d(q, p)});
  }
  return t;
}

// S * T for every pose (a rigid pose in S's frame, translation scaled).
inline Trajectory Transformed(const Trajectory& in, const Sim3d& S, std::string source = "transformed") {
  Trajectory out = in;
  out.source = std::move(source);
  for (StampedPose& p : out.poses) p.T_w_x = S * p.T_w_x;
  return out;
}

inline Sim3d ExampleSim3() {
  return Sim3d(2.5, ExpSO3(Eigen::Vector3d(0.3, -1.2, 2.0)), Eigen::Vector3d(10.0, -4.0, 2.5));
}

}  // namespace attslam::eval::testing
