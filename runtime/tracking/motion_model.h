// The constant-velocity motion model of ORB-SLAM's Tracking (mVelocity): the relative motion between the last two
// tracked frames, applied once more to predict the next pose.
//
//   velocity     V = T_c_w(k) T_c_w(k-1)^-1          (maps camera k-1 to camera k)
//   prediction   T_c_w(k+1) ~ V T_c_w(k)
// It is valid only between two consecutive tracked frames: a lost frame, a reset or a fresh initialisation
// invalidates it, and the next frame tries the reference keyframe instead.
#pragma once

#include "runtime/core/lie.h"

namespace attslam::tracking {

class MotionModel {
 public:
  bool valid() const { return valid_; }
  const SE3d& velocity() const { return velocity_; }

  // After frame k was tracked at T_c_w, following frame k-1 at last_T_c_w.
  void Update(const SE3d& T_c_w, const SE3d& last_T_c_w) {
    velocity_ = T_c_w * last_T_c_w.inverse();
    valid_ = true;
  }
  void Invalidate() { valid_ = false; }
  // The pose guess for the frame after the one at last_T_c_w (meaningful only while valid()).
  SE3d Predict(const SE3d& last_T_c_w) const { return velocity_ * last_T_c_w; }

 private:
  SE3d velocity_;
  bool valid_ = false;
};

}  // namespace attslam::tracking
