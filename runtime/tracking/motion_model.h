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
  // After frame k was tracked at T_c_w, `frames` frames after one at past_T_c_w (no frame tracked between): the
  // constant velocity that covers that motion in `frames` steps, V = Exp(Log(T_c_w past_T_c_w^-1) / frames).
  // The first frame tracked after the init worker's map is a few frames after keyframe 2 (tracker.h).
  void UpdateOver(const SE3d& T_c_w, const SE3d& past_T_c_w, int frames) {
    if (frames <= 1) {
      Update(T_c_w, past_T_c_w);
      return;
    }
    velocity_ = SE3d::Exp((T_c_w * past_T_c_w.inverse()).Log() / static_cast<double>(frames));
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
