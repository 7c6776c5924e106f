// Pairing the poses of an estimate with those of the ground truth, before any metric is computed.
//
// By time (TUM / EuRoC files, TUM benchmark's associate.py rule): every (estimate i, ground truth j) with
// |t_est_i - t_gt_j| <= max_dt is a candidate; candidates are taken greedily in increasing |dt| (ties: lower
// estimate index, then lower ground-truth index) and a candidate is kept when neither pose is paired yet. So
// the pairing is one-to-one and an estimate pose gets its nearest ground-truth pose unless a closer estimate
// pose took it first. This is what evo's associate_trajectories gives whenever its nearest-neighbour choice
// is one-to-one (ground truth denser than the estimate, as with EuRoC's 200 Hz ground truth); unlike TUM's
// script, |dt| == max_dt is accepted (evo's `<=`), which is exact here because stamps are integer ns.
//
// By index (KITTI poses, which carry no stamps; the slambook2 pair): pose k with pose k; both trajectories
// must have the same number of poses.
//
// Pairs come out sorted by the estimate index. The ground-truth indices then increase as well, except where both
// trajectories are sampled more densely than max_dt and a pose that lost its nearest partner falls back to one
// on the other side of a neighbour (TUM's script behaves the same).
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
  double max_abs_dt_s = 0;  // the largest |t_est - t_gt| among the pairs (0 for index pairing)
  std::size_t size() const { return pairs.size(); }
};

inline constexpr double kDefaultMaxDtS = 0.01;  // 10 ms, evo's and TUM's default

// Errors: an empty trajectory (InvalidArgument naming which one and its source), stamps that do not increase
// strictly (InvalidArgument naming the file and pose index), max_dt < 0, trajectories whose time ranges do not
// overlap (OutOfRange, giving both ranges), or no pair within max_dt (OutOfRange).
Result<Association> AssociateByTime(const Trajectory& gt, const Trajectory& est, double max_dt_s = kDefaultMaxDtS);
// Errors: an empty trajectory; different numbers of poses (InvalidArgument giving both counts and files).
Result<Association> AssociateByIndex(const Trajectory& gt, const Trajectory& est);

Result<Association> Associate(const Trajectory& gt, const Trajectory& est, Pairing pairing,
                              double max_dt_s = kDefaultMaxDtS);

// For messages: "ground truth (gt.txt)".
std::string DescribeTrajectory(std::string_view role, const Trajectory& t);

}  // namespace attslam::eval
