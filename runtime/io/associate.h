// Ground truth at the frame stamps.
//
// Ground truth is sampled at its own rate (EuRoC: 200 Hz Vicon / Leica, 20 Hz re-computed), so a frame stamp
// usually falls between two samples. A frame gets
//   - the sample itself when a ground-truth stamp equals the frame stamp;
//   - the interpolation between the bracketing samples a <= t <= b when both are within max_dt_ns of t:
//       s = (t - t_a) / (t_b - t_a),  p = (1 - s) p_a + s p_b,  q = slerp(q_a, q_b, s)
//     (translation and rotation interpolated separately, as evo and the TUM tools do);
//   - else the nearest sample when it is within max_dt_ns;
//   - else nothing (the frame lies outside the ground truth or in a gap of it).
#pragma once

#include <optional>
#include <vector>

#include "runtime/core/trajectory.h"
#include "runtime/io/image.h"

namespace attslam::io {

// `gt` must have strictly increasing stamps (what every reader returns). One entry per stamp, in order.
std::vector<std::optional<SE3d>> AssociateGroundTruth(const std::vector<TimestampNs>& stamps, const Trajectory& gt,
                                                      TimestampNs max_dt_ns);
std::vector<std::optional<SE3d>> AssociateGroundTruth(const std::vector<ImageFrame>& frames, const Trajectory& gt,
                                                      TimestampNs max_dt_ns);

// The pose at `t_ns` by the rule above, or nullopt.
std::optional<SE3d> GroundTruthAt(const Trajectory& gt, TimestampNs t_ns, TimestampNs max_dt_ns);

}  // namespace attslam::io
