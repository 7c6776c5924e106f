// The built-in trajectory of `attslam synth` and of README's main job: about 60 s of EuRoC-like MAV flight in a
// room, so that the product runs end to end on a machine with no data at all.
#pragma once

#include "runtime/core/trajectory.h"

namespace attslam::synth {

struct DefaultTrajectoryOptions {
  double duration_s = 60.0;  // of the flight (after the hand-held start, when there is one)
  // A start as EuRoC's MH sequences have one: the camera shaken in the hand for hand_held_s seconds around the
  // flight's first pose (translations of ~10 cm and turns of a few degrees at 0.5 to 2 Hz, eased in and out), then
  // standing still there for still_s, then taking off into the flight with a 2 s acceleration from rest. 0: the
  // flight from the first sample.
  double hand_held_s = 0.0;
  double still_s = 0.0;
  double rate_hz = 200.0;                      // as EuRoC's Vicon ground truth
  TimestampNs t0_ns = 1'400'000'000'000'000'000;  // an EuRoC-like epoch, so stamps look like the real ones
};

// Body-frame poses T_w_b (frame "body") for a camera mounted with `T_b_c`.
//
// The camera flies a smooth figure over a ~4 x 3 m area at 1 to 1.7 m height, 0.3 to 0.8 m/s, translating from the
// first sample (a monocular system cannot initialise from pure rotation, and EuRoC's MAVs take off moving). It looks
// out towards the walls, horizontal within ~10 degrees, and turns slowly (yaw within +-60 degrees), as a MAV
// pilot flying a survey would.
//   p(t)   = (1.6 sin(2 pi t/31 + 0.3) + 0.4 sin(2 pi t/7.3),  1.2 sin(2 pi t/23 + 1.1) + 0.3 cos(2 pi t/5.9),
//             1.3 + 0.3 sin(2 pi t/13 + 0.5))
//   yaw(t) = 0.9 sin(2 pi t/40) + 0.2 sin(2 pi t/9),  pitch(t) = 0.1 + 0.08 sin(2 pi t/11),  roll(t) = 0.05 sin(2 pi t/7)
Trajectory DefaultTrajectory(const SE3d& T_b_c, const DefaultTrajectoryOptions& options = {});

// The camera pose of the default flight at time t (seconds from its start).
SE3d DefaultCameraPose(double t_s);
// The camera pose at t of the whole trajectory `options` describe (hand-held start, stand-still, flight).
SE3d DefaultCameraPose(double t_s, const DefaultTrajectoryOptions& options);

}  // namespace attslam::synth
