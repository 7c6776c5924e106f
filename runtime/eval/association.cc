#include "runtime/eval/association.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "kernels/common/format.h"

namespace attslam::eval {

namespace {

std::string FormatSeconds(TimestampNs t_ns) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", NsToSeconds(t_ns));
  return buf;
}

// [earliest, latest] stamp: the rows need not be sorted.
std::string TimeRange(const Trajectory& t) {
  const auto [lo, hi] = std::minmax_element(t.poses.begin(), t.poses.end(),
                                            [](const StampedPose& x, const StampedPose& y) { return x.t_ns < y.t_ns; });
  return "[" + FormatSeconds(lo->t_ns) + ", " + FormatSeconds(hi->t_ns) + "] s";
}

Status CheckNonEmpty(std::string_view role, const Trajectory& t) {
  if (t.empty()) return Status::InvalidArgument(DescribeTrajectory(role, t) + ": the trajectory has no poses");
  return Status::Ok();
}

// |a - b| without overflow: the difference of two int64 always fits in uint64.
std::uint64_t AbsDiff(TimestampNs a, TimestampNs b) {
  return a >= b ? static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b)
                : static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a);
}

// Seconds (finite, >= 0) to ns; anything beyond int64 ns is "no limit".
std::uint64_t MaxDtNs(double max_dt_s) {
  if (max_dt_s * 1e9 >= 9.2e18) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(std::llround(max_dt_s * 1e9));
}

// The estimate's stamps + offset, or InvalidArgument when a stamp leaves int64 ns.
Result<std::vector<TimestampNs>> ShiftedStamps(const Trajectory& est, TimestampNs offset_ns) {
  constexpr TimestampNs kMax = std::numeric_limits<TimestampNs>::max();
  constexpr TimestampNs kMin = std::numeric_limits<TimestampNs>::min();
  std::vector<TimestampNs> t;
  t.reserve(est.size());
  for (std::size_t k = 0; k < est.size(); ++k) {
    const TimestampNs s = est.poses[k].t_ns;
    if ((offset_ns > 0 && s > kMax - offset_ns) || (offset_ns < 0 && s < kMin - offset_ns)) {
      return Status::InvalidArgument(DescribeTrajectory("estimate", est) + ": pose " + std::to_string(k) + " at " +
                                     FormatSeconds(s) + " s shifted by the offset leaves the range of int64 ns");
    }
    t.push_back(s + offset_ns);
  }
  return t;
}

// The long trajectory's rows sorted by (stamp, file index), for nearest-stamp queries that answer as numpy's
// argmin over the rows in file order does.
class NearestStamp {
 public:
  explicit NearestStamp(const std::vector<TimestampNs>& stamps) : order_(stamps.size()) {
    for (std::size_t j = 0; j < order_.size(); ++j) order_[j] = j;
    std::sort(order_.begin(), order_.end(), [&stamps](std::size_t a, std::size_t b) {
      return stamps[a] != stamps[b] ? stamps[a] < stamps[b] : a < b;
    });
    sorted_.reserve(order_.size());
    for (std::size_t j : order_) sorted_.push_back(stamps[j]);
    // group_first_[k]: the first sorted position with the stamp of position k, which holds the lowest file index
    // of that stamp.
    group_first_.resize(order_.size());
    for (std::size_t k = 0; k < order_.size(); ++k) {
      group_first_[k] = (k > 0 && sorted_[k] == sorted_[k - 1]) ? group_first_[k - 1] : k;
    }
  }

  // The row j minimising |stamps[j] - t|, the lowest j among equal minima; and that |dt|. Needs stamps non-empty.
  // The minimum is attained by the largest stamp below t or the smallest stamp >= t; within an equal-stamp
  // group the lowest index is the group's first sorted position (lower_bound lands on it for the stamp >= t).
  std::pair<std::size_t, std::uint64_t> Find(TimestampNs t) const {
    const std::size_t p =
        static_cast<std::size_t>(std::lower_bound(sorted_.begin(), sorted_.end(), t) - sorted_.begin());
    std::size_t best = 0;
    std::uint64_t best_dt = std::numeric_limits<std::uint64_t>::max();
    bool found = false;
    if (p < sorted_.size()) {
      best = order_[p];
      best_dt = AbsDiff(sorted_[p], t);
      found = true;
    }
    if (p > 0) {
      const std::size_t below = order_[group_first_[p - 1]];
      const std::uint64_t dt = AbsDiff(t, sorted_[p - 1]);
      if (!found || dt < best_dt || (dt == best_dt && below < best)) {
        best = below;
        best_dt = dt;
      }
    }
    return {best, best_dt};
  }

 private:
  std::vector<std::size_t> order_;        // row indices by (stamp, index)
  std::vector<TimestampNs> sorted_;       // their stamps
  std::vector<std::size_t> group_first_;  // see the constructor
};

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

Result<Association> AssociateByTime(const Trajectory& gt, const Trajectory& est, double max_dt_s, double offset_s) {
  ATTSLAM_RETURN_IF_ERROR(CheckNonEmpty("ground truth", gt));
  ATTSLAM_RETURN_IF_ERROR(CheckNonEmpty("estimate", est));
  if (!(max_dt_s >= 0) || !std::isfinite(max_dt_s)) {
    return Status::InvalidArgument("max_dt: must be a finite number >= 0 s, got " + MessageNumber(max_dt_s));
  }
  if (!std::isfinite(offset_s) || std::abs(offset_s) > kMaxAbsOffsetS) {
    return Status::InvalidArgument("offset: must be a finite number of seconds within +-" +
                                   MessageNumber(kMaxAbsOffsetS) + ", got " + MessageNumber(offset_s));
  }
  const std::uint64_t max_dt_ns = MaxDtNs(max_dt_s);
  const auto offset_ns = static_cast<TimestampNs>(std::llround(offset_s * 1e9));
  ATTSLAM_ASSIGN_OR_RETURN(const std::vector<TimestampNs> est_t, ShiftedStamps(est, offset_ns));
  std::vector<TimestampNs> gt_t;
  gt_t.reserve(gt.size());
  for (const StampedPose& p : gt.poses) gt_t.push_back(p.t_ns);

  // evo: snd_longer = len(est) > len(gt); the short trajectory's rows, in file order, look up the long one.
  const bool est_longer = est.size() > gt.size();
  const std::vector<TimestampNs>& short_t = est_longer ? gt_t : est_t;
  const NearestStamp nearest(est_longer ? est_t : gt_t);

  Association a;
  a.offset_s = NsToSeconds(offset_ns);
  a.follows_gt_rows = est_longer;
  std::uint64_t max_abs_dt = 0;
  for (std::size_t i = 0; i < short_t.size(); ++i) {
    const auto [j, dt] = nearest.Find(short_t[i]);
    if (dt > max_dt_ns) continue;
    a.pairs.push_back(est_longer ? PosePair{i, j} : PosePair{j, i});
    max_abs_dt = std::max(max_abs_dt, dt);
  }
  if (a.pairs.empty()) {
    const auto [gt_lo, gt_hi] = std::minmax_element(gt_t.begin(), gt_t.end());
    const auto [est_lo, est_hi] = std::minmax_element(est_t.begin(), est_t.end());
    const bool apart = AbsDiff(*est_lo, *gt_hi) > max_dt_ns && *est_lo > *gt_hi;
    const bool before = AbsDiff(*gt_lo, *est_hi) > max_dt_ns && *est_hi < *gt_lo;
    const std::string what = (apart || before) ? "no overlap in time" : "no estimate pose has a ground-truth pose";
    return Status::OutOfRange(
        what + " within max_dt = " + MessageNumber(max_dt_s) + " s (evo's max_diff) with offset " +
        MessageNumber(offset_s) + " s added to the estimate's stamps: " + DescribeTrajectory("ground truth", gt) +
        " spans " + TimeRange(gt) + ", " + DescribeTrajectory("estimate", est) + " spans " + TimeRange(est));
  }
  a.max_abs_dt_s = static_cast<double>(max_abs_dt) * 1e-9;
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

Result<Association> Associate(const Trajectory& gt, const Trajectory& est, Pairing pairing, double max_dt_s,
                              double offset_s) {
  if (pairing == Pairing::kByIndex) return AssociateByIndex(gt, est);
  return AssociateByTime(gt, est, max_dt_s, offset_s);
}

StampDisorder CountStampDisorder(const Trajectory& t) {
  StampDisorder d;
  std::vector<TimestampNs> stamps;
  stamps.reserve(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (k > 0 && t.poses[k].t_ns < t.poses[k - 1].t_ns) ++d.out_of_order;
    stamps.push_back(t.poses[k].t_ns);
  }
  // Rows that repeat an earlier stamp: the rows minus the distinct stamps.
  std::sort(stamps.begin(), stamps.end());
  d.repeated = static_cast<std::size_t>(stamps.end() - std::unique(stamps.begin(), stamps.end()));
  return d;
}

}  // namespace attslam::eval
