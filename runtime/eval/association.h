// Pairing the poses of an estimate with those of the ground truth, before any metric is computed.
//
// By time (TUM / EuRoC files): evo's rule, evo.core.sync.associate_trajectories(traj_ref, traj_est, max_diff,
// offset_2) with matching_time_indices (github.com/MichaelGrupp/evo, evo/core/sync.py), the reference here:
//   * the estimate's stamps are shifted by +offset (evo adds offset_2 to the second trajectory; when the ground
//     truth is the longer one it subtracts the offset from the ground truth's stamps, the same dt);
//   * "short" is the trajectory with fewer poses, "long" the other one; on equal counts the ground truth is long
//     (evo's snd_longer = len(est) > len(gt));
//   * for each row i of the short trajectory, in file order, the long row j minimising |t_long_j - t_short_i|
//     (numpy argmin: the first row in file order on ties) is paired when that |dt| <= max_dt (evo's `<=`);
//   * a long row may be paired with several short rows (the pairing is not one-to-one), and rows with repeated or
//     decreasing stamps are paired like any other (ORB-SLAM writes repeated stamps after a reset);
//   * pairs come out in the short trajectory's row order.
// evo searches every long row for every short row (O(n m)); here the long rows are sorted once by (stamp, file
// index), so the nearest stamps below and above t are found by binary search and the first row of each equal-stamp
// group is the lowest file index: O((n + m) log m), the same pairs. Stamps are integer ns, so ties and
// |dt| == max_dt are exact; evo compares float seconds, where stamps near 1.4e9 s carry ~2e-7 s of rounding, so
// at an exact tie or exactly max_dt it may decide either way.
// For sorted trajectories and a ground truth denser than the estimate (EuRoC's 200 Hz) every estimate pose gets
// its nearest ground-truth pose, as with the greedy one-to-one rule of TUM's associate.py that this replaced.
//
// By index (KITTI poses, which carry no stamps; the slambook2 pair): pose k with pose k; both trajectories
// must have the same number of poses.
//
// Downstream (metrics.h): alignment, ATE and the SE(3) log error do not depend on the order of the pairs; RPE's
// "consecutive" pairs are consecutive in pair order, i.e. in the short trajectory's file order, and its path
// length walks the ground truth in that order, exactly as evo computes them on its synchronised trajectories.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/core/trajectory.h"

namespace attslam::eval {

enum class Pairing { kByTime, kByIndex };
std::string_view PairingName(Pairing pairing);  // "time", "index"
// "time" | "index"; anything else is InvalidArgument naming the choices.
Result<Pairing> ParsePairing(std::string_view name);

struct PosePair {
  std::size_t gt = 0;   // index into the ground truth's poses
  std::size_t est = 0;  // index into the estimate's poses
};

struct Association {
  std::vector<PosePair> pairs;
  double max_abs_dt_s = 0;  // the largest |t_est + offset - t_gt| among the pairs (0 for index pairing)
  double offset_s = 0;      // the offset added to the estimate's stamps (0 for index pairing)
  // By time: true when the ground truth had fewer poses, so each ground-truth row looked for its nearest estimate
  // row and the pairs follow the ground truth's row order; false when they follow the estimate's.
  bool follows_gt_rows = false;
  std::size_t size() const { return pairs.size(); }
};

inline constexpr double kDefaultMaxDtS = 0.01;  // 10 ms, evo's and TUM's default
// |offset| beyond this is refused: stamps shifted by it could leave int64 nanoseconds.
inline constexpr double kMaxAbsOffsetS = 1e9;

// Errors: an empty trajectory (InvalidArgument naming which one and its source), max_dt < 0 or not finite, an
// offset that is not finite or beyond kMaxAbsOffsetS (InvalidArgument), or no pair within max_dt (OutOfRange,
// naming both files with their time ranges, max_dt and the offset; "no overlap in time" when the ranges are
// further apart than max_dt). Stamps may repeat and need not be sorted.
Result<Association> AssociateByTime(const Trajectory& gt, const Trajectory& est, double max_dt_s = kDefaultMaxDtS,
                                    double offset_s = 0);
// Errors: an empty trajectory; different numbers of poses (InvalidArgument giving both counts and files).
Result<Association> AssociateByIndex(const Trajectory& gt, const Trajectory& est);

// offset_s applies to pairing by time only.
Result<Association> Associate(const Trajectory& gt, const Trajectory& est, Pairing pairing,
                              double max_dt_s = kDefaultMaxDtS, double offset_s = 0);

// How far a trajectory's stamps are from the strict order (for the warning of `attslam eval`):
//   repeated     rows whose stamp equals that of an earlier row (anywhere before it in the file);
//   out_of_order rows whose stamp is earlier than the stamp of the row just before them (backward steps).
// Both are 0 exactly when the stamps increase strictly.
struct StampDisorder {
  std::size_t repeated = 0;
  std::size_t out_of_order = 0;
  bool any() const { return repeated > 0 || out_of_order > 0; }
};
StampDisorder CountStampDisorder(const Trajectory& t);

// For messages: "ground truth (gt.txt)".
std::string DescribeTrajectory(std::string_view role, const Trajectory& t);

}  // namespace attslam::eval
