#include "runtime/eval/association.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>

namespace attslam::eval {
namespace {

std::string FormatSeconds(TimestampNs t_ns) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", NsToSeconds(t_ns));
  return buf;
}

std::string FormatNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

std::string TimeRange(const Trajectory& t) {
  return "[" + FormatSeconds(t.poses.front().t_ns) + ", " + FormatSeconds(t.poses.back().t_ns) + "] s";
}

Status CheckNonEmpty(std::string_view role, const Trajectory& t) {
  if (t.empty()) return Status::InvalidArgument(DescribeTrajectory(role, t) + ": the trajectory has no poses");
  return Status::Ok();
}

Status CheckIncreasing(std::string_view role, const Trajectory& t) {
  for (std::size_t k = 1; k < t.poses.size(); ++k) {
    if (t.poses[k].t_ns <= t.poses[k - 1].t_ns) {
      return Status::InvalidArgument(DescribeTrajectory(role, t) + ": stamps must increase strictly, pose " +
                                     std::to_string(k) + " at " + FormatSeconds(t.poses[k].t_ns) + " s follows " +
                                     FormatSeconds(t.poses[k - 1].t_ns) + " s");
    }
  }
  return Status::Ok();
}

}  // namespace

std::string_view PairingName(Pairing pairing) {
  switch (pairing) {
    case Pairing::kByTime:
      return "time";
    case Pairing::kByIndex:
      return "index";
  }
  return "?";
}

Result<Pairing> ParsePairing(std::string_view name) {
  if (name == "time") return Pairing::kByTime;
  if (name == "index") return Pairing::kByIndex;
  return Status::InvalidArgument("pairing: expected time or index, got '" + std::string(name) + "'");
}

std::string DescribeTrajectory(std::string_view role, const Trajectory& t) {
  return std::string(role) + " (" + (t.source.empty() ? std::string("no source file") : t.source) + ")";
}

Result<Association> AssociateByTime(const Trajectory& gt, const Trajectory& est, double max_dt_s) {
  ATTSLAM_RETURN_IF_ERROR(CheckNonEmpty("ground truth", gt));
  ATTSLAM_RETURN_IF_ERROR(CheckNonEmpty("estimate", est));
  ATTSLAM_RETURN_IF_ERROR(CheckIncreasing("ground truth", gt));
  ATTSLAM_RETURN_IF_ERROR(CheckIncreasing("estimate", est));
  if (!(max_dt_s >= 0) || !std::isfinite(max_dt_s)) {
    return Status::InvalidArgument("max_dt: must be a finite number >= 0 s, got " + FormatNumber(max_dt_s));
  }
  const auto max_dt_ns = static_cast<TimestampNs>(std::llround(max_dt_s * 1e9));
  const std::string ranges = DescribeTrajectory("ground truth", gt) + " spans " + TimeRange(gt) + ", " +
                             DescribeTrajectory("estimate", est) + " spans " + TimeRange(est);
  if (est.poses.back().t_ns + max_dt_ns < gt.poses.front().t_ns ||
      est.poses.front().t_ns > gt.poses.back().t_ns + max_dt_ns) {
    return Status::OutOfRange("no overlap in time: " + ranges);
  }

  // Candidates (|dt|, est, gt). Both stamp lists are sorted, so each estimate pose's window of ground-truth
  // poses starts at or after the previous one's.
  std::vector<std::tuple<TimestampNs, std::size_t, std::size_t>> candidates;
  std::size_t first = 0;
  for (std::size_t i = 0; i < est.poses.size(); ++i) {
    const TimestampNs t = est.poses[i].t_ns;
    while (first < gt.poses.size() && gt.poses[first].t_ns < t - max_dt_ns) ++first;
    for (std::size_t j = first; j < gt.poses.size() && gt.poses[j].t_ns <= t + max_dt_ns; ++j) {
      const TimestampNs dt = gt.poses[j].t_ns - t;
      candidates.emplace_back(dt < 0 ? -dt : dt, i, j);
    }
  }
  std::sort(candidates.begin(), candidates.end());

  Association a;
  std::vector<bool> est_used(est.poses.size(), false);
  std::vector<bool> gt_used(gt.poses.size(), false);
  TimestampNs max_abs_dt = 0;
  for (const auto& [dt, i, j] : candidates) {
    if (est_used[i] || gt_used[j]) continue;
    est_used[i] = true;
    gt_used[j] = true;
    a.pairs.push_back({j, i});
    max_abs_dt = std::max(max_abs_dt, dt);
  }
  if (a.pairs.empty()) {
    return Status::OutOfRange("no estimate pose has a ground-truth pose within max_dt = " + FormatNumber(max_dt_s) +
                              " s: " + ranges);
  }
  std::sort(a.pairs.begin(), a.pairs.end(), [](const PosePair& x, const PosePair& y) { return x.est < y.est; });
  a.max_abs_dt_s = NsToSeconds(max_abs_dt);
  return a;
}

Result<Association> AssociateByIndex(const Trajectory& gt, const Trajectory& est) {
  ATTSLAM_RETURN_IF_ERROR(CheckNonEmpty("ground truth", gt));
  ATTSLAM_RETURN_IF_ERROR(CheckNonEmpty("estimate", est));
  if (gt.size() != est.size()) {
    return Status::InvalidArgument(
        "pairing by index needs the same number of poses: " + DescribeTrajectory("ground truth", gt) + " has " +
        std::to_string(gt.size()) + ", " + DescribeTrajectory("estimate", est) + " has " + std::to_string(est.size()));
  }
  Association a;
  a.pairs.reserve(gt.size());
  for (std::size_t k = 0; k < gt.size(); ++k) a.pairs.push_back({k, k});
  return a;
}

Result<Association> Associate(const Trajectory& gt, const Trajectory& est, Pairing pairing, double max_dt_s) {
  if (pairing == Pairing::kByIndex) return AssociateByIndex(gt, est);
  return AssociateByTime(gt, est, max_dt_s);
}

}  // namespace attslam::eval
