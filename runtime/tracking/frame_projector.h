// Projection of map points into a frame being tracked: the pinhole of the undistorted image (keypoints are
// matched at their undistorted positions) and the undistorted image bounds (ORB-SLAM's mnMinX .. mnMaxY).
//
//   p_c = T_c_w p_w,   uv = (fx x / z + cx, fy y / z + cy)
// A point projects when z > 0 and min_x <= u < max_x, min_y <= v < max_y.
#pragma once

#include <Eigen/Core>

#include "runtime/core/camera.h"
#include "runtime/core/lie.h"

namespace attslam::tracking {

struct FrameProjector {
  double fx = 1, fy = 1, cx = 0, cy = 0;
  ImageBounds bounds;

  static FrameProjector Make(const Camera& camera, const ImageBounds& bounds) {
    return {camera.fx(), camera.fy(), camera.cx(), camera.cy(), bounds};
  }

  // *p_c and *uv as above; false behind the camera or outside the bounds (*uv is set whenever z > 0).
  bool Project(const Eigen::Vector3d& p_w, const SE3d& T_c_w, Eigen::Vector3d* p_c, Eigen::Vector2d* uv) const {
    *p_c = T_c_w * p_w;
    if (p_c->z() <= 0) return false;
    const double inv_z = 1.0 / p_c->z();
    *uv = Eigen::Vector2d(fx * p_c->x() * inv_z + cx, fy * p_c->y() * inv_z + cy);
    return uv->x() >= bounds.min_x && uv->x() < bounds.max_x && uv->y() >= bounds.min_y && uv->y() < bounds.max_y;
  }
};

}  // namespace attslam::tracking
