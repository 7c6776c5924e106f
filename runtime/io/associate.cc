#include "runtime/io/associate.h"

#include <algorithm>

namespace attslam::io {

std::optional<SE3d> GroundTruthAt(const Trajectory& gt, TimestampNs t_ns, TimestampNs max_dt_ns) {
  const std::vector<StampedPose>& p = gt.poses;
  if (p.empty()) return std::nullopt;
  // First sample with stamp >= t.
  const auto after =
      std::lower_bound(p.begin(), p.end(), t_ns, [](const StampedPose& s, TimestampNs t) { return s.t_ns < t; });
  if (after != p.end() && after->t_ns == t_ns) return after->T_w_x;
  const bool has_after = after != p.end() && after->t_ns - t_ns <= max_dt_ns;
  const bool has_before = after != p.begin() && t_ns - std::prev(after)->t_ns <= max_dt_ns;
  if (has_before && has_after) {
    const StampedPose& a = *std::prev(after);
    const StampedPose& b = *after;
    const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    const Eigen::Vector3d t = (1.0 - s) * a.T_w_x.translation() + s * b.T_w_x.translation();
    const Eigen::Quaterniond q = a.T_w_x.unit_quaternion().slerp(s, b.T_w_x.unit_quaternion());
    return SE3d(q, t);
  }
  if (has_before) return std::prev(after)->T_w_x;
  if (has_after) return after->T_w_x;
  return std::nullopt;
}

std::vector<std::optional<SE3d>> AssociateGroundTruth(const std::vector<TimestampNs>& stamps, const Trajectory& gt,
                                                      TimestampNs max_dt_ns) {
  std::vector<std::optional<SE3d>> out;
  out.reserve(stamps.size());
  for (TimestampNs t : stamps) out.push_back(GroundTruthAt(gt, t, max_dt_ns));
  return out;
}

std::vector<std::optional<SE3d>> AssociateGroundTruth(const std::vector<ImageFrame>& frames, const Trajectory& gt,
                                                      TimestampNs max_dt_ns) {
  std::vector<TimestampNs> stamps;
  stamps.reserve(frames.size());
  for (const ImageFrame& f : frames) stamps.push_back(f.t_ns);
  return AssociateGroundTruth(stamps, gt, max_dt_ns);
}

}  // namespace attslam::io
