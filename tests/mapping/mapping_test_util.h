// Hand-built scenes for the mapping tests: a distortion-free EuRoC-like pinhole camera, ORB-SLAM's 8-level 1.2
// pyramid, and keyframes whose keypoints are the exact projections of known world points, each world point
// carrying one random descriptor (random descriptors are ~128 bits apart, far beyond the matcher's 50), so the
// searches find exactly the true correspondences.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "runtime/core/calibration.h"
#include "runtime/core/camera.h"
#include "runtime/core/lie.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/map_types.h"

namespace attslam::mapping::test_util {

inline constexpr ImageBounds kBounds{0.0, 752.0, 0.0, 480.0};

inline Camera MakeCamera() {
  CameraCalibration c = EurocCam0Calibration();
  c.distortion = {0.0, 0.0, 0.0, 0.0};  // undistorted = distorted
  Result<Camera> camera = Camera::Create(c);
  EXPECT_TRUE(camera.ok());
  return *camera;
}

inline frontend::ScalePyramid Pyramid() {
  return frontend::ScalePyramid::Make(8, 1.2);
}

// Pixel of p_w in a camera at T_c_w (pinhole, no bounds check).
inline Eigen::Vector2d Project(const Camera& camera, const SE3d& T_c_w, const Eigen::Vector3d& p_w) {
  const Eigen::Vector3d p = T_c_w * p_w;
  return {camera.fx() * p.x() / p.z() + camera.cx(), camera.fy() * p.y() / p.z() + camera.cy()};
}

// T_c_w of a camera with identity rotation centred at c.
inline SE3d Centred(const Eigen::Vector3d& c) {
  return SE3d(Eigen::Matrix3d::Identity(), -c);
}

using Descriptor = std::array<std::uint8_t, 32>;

// World points with a descriptor each, and keyframe data observing chosen ones.
class Scene {
 public:
  explicit Scene(std::uint32_t seed = 1) : rng_(seed), camera_(MakeCamera()) {}

  const Camera& camera() const { return camera_; }

  int AddPoint(const Eigen::Vector3d& p_w) {
    std::uniform_int_distribution<int> byte(0, 255);
    Descriptor d;
    for (std::uint8_t& b : d) b = static_cast<std::uint8_t>(byte(rng_));
    points_.push_back(p_w);
    descriptors_.push_back(d);
    return static_cast<int>(points_.size()) - 1;
  }
  const Eigen::Vector3d& point(int w) const { return points_[w]; }
  const Descriptor& descriptor(int w) const { return descriptors_[w]; }

  // A keyframe at T_c_w whose keypoint k is world point world[k], projected exactly, at level levels[k] (0 past
  // the end), angle 0, weight weights[k] (1 past the end); the grid built over kBounds.
  std::shared_ptr<map::KeyFrameData> Observe(map::KeyFrameId id, const SE3d& T_c_w, const std::vector<int>& world,
                                             const std::vector<int>& levels = {},
                                             const std::vector<float>& weights = {}) const {
    auto d = std::make_shared<map::KeyFrameData>();
    d->id = id;
    d->frame_index = id * 10;
    d->stamp = id * 1000;
    for (std::size_t k = 0; k < world.size(); ++k) {
      const Eigen::Vector2d uv = Project(camera_, T_c_w, points_[world[k]]);
      kernels::orb::Keypoint kp;
      kp.x = static_cast<float>(uv.x());
      kp.y = static_cast<float>(uv.y());
      kp.level = k < levels.size() ? levels[k] : 0;
      kp.angle = 0.0f;
      kp.size = 31.0f;
      d->features.keypoints.push_back(kp);
      d->features.undistorted.push_back(uv);
      const Descriptor& desc = descriptors_[world[k]];
      d->features.descriptors.insert(d->features.descriptors.end(), desc.begin(), desc.end());
      d->weights.push_back(k < weights.size() ? weights[k] : 1.0f);
    }
    std::vector<std::uint32_t> scratch;
    frontend::BuildFeatureGrid(kBounds, d->features.undistorted, &d->features.grid, &scratch);
    return d;
  }

 private:
  std::mt19937 rng_;
  Camera camera_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<Descriptor> descriptors_;
};

// 0, 1, ..., n - 1 shifted by `first`.
inline std::vector<int> Range(int first, int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = first + i;
  return v;
}

inline std::vector<int> Concat(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace attslam::mapping::test_util
