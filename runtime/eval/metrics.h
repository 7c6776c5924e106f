// Trajectory error metrics on associated pose pairs (association.h), after an alignment (alignment.h).
//
// For the k-th associated pair write Q_k = T_w_x of the ground truth and P_k = S_gt_est * T_w_x of the estimate
// (the aligned estimate; Sim3d * SE3d keeps it rigid and scales its translation).
//   ATE (absolute trajectory error, evo's APE on the translation part):  e_k = || t(Q_k) - t(P_k) ||.
//   RPE (relative pose error, Sturm et al. 2012):  for a pair of sequence positions (i, j)
//       E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j),   translation error ||t(E_ij)||, rotation error |Log(R(E_ij))|.
//     Relative errors do not change under an se3 alignment; a sim3 alignment fixes the estimate's scale.
//   SE(3) log RMSE (slambook2 ch4), on the raw estimate, no alignment:
//       sqrt( (1/n) sum_k || Log(Q_k^-1 T_est_k) ||^2 ),  Log the 6-vector (upsilon, omega) of lie.h.
#pragma once

#include <cstddef>
#include <string_view>
#include <utility>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/core/lie.h"
#include "runtime/core/trajectory.h"
#include "runtime/eval/alignment.h"
#include "runtime/eval/association.h"
#include "runtime/eval/stats.h"

namespace attslam::eval {

// Body-frame poses to camera-frame poses with the extrinsic T_b_c (EuRoC's T_BS):  T_w_c = T_w_b * T_b_c.
// The world frame is unchanged; frame becomes "camera".
Trajectory BodyToCamera(const Trajectory& body, const SE3d& T_b_c);

struct AteResult {
  ErrorStats translation;      // metres (in the ground truth's units)
  std::vector<double> errors;  // e_k per associated pair, in pair order
};
// Needs a non-empty association whose indices are valid for gt and est (checked).
AteResult ComputeAte(const Trajectory& gt, const Trajectory& est, const Association& assoc, const Sim3d& S_gt_est);

enum class DeltaUnit {
  kFrames,  // sequence positions of the association: pairs (0, d), (d, 2d), ...
  kMetres,  // path length: a new pair end each time the travelled distance reaches delta
};
std::string_view DeltaUnitName(DeltaUnit unit);  // "frames", "m"
Result<DeltaUnit> ParseDeltaUnit(std::string_view name);

// Which trajectory's path length selects the pairs for kMetres. Current evo measures along the reference
// (its --pairs_from_reference, the default here); older evo measured along the estimate.
enum class PathFrom { kGroundTruth, kEstimate };

struct RpeOptions {
  double delta = 1;  // frames (a whole number >= 1) or metres (> 0)
  DeltaUnit unit = DeltaUnit::kFrames;
  PathFrom path_from = PathFrom::kGroundTruth;
};

struct RpeResult {
  ErrorStats translation;                                  // metres
  ErrorStats rotation;                                     // radians
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // sequence positions (into assoc.pairs) compared
};

// Pair selection follows evo's consecutive (non all-pairs) mode:
//   frames: positions 0, d, 2d, ... and the pairs between neighbours;
//   metres: walking along the path, accumulate ||p_k - p_{k-1}||; each time the sum reaches delta, position k
//     is marked and the sum restarts at 0; pairs are consecutive marks (the start, position 0, is not a mark).
// Errors: a delta that is not valid for its unit (InvalidArgument), or no pair (OutOfRange: the delta is longer
// than the trajectory; the message gives the number of poses or the path length).
Result<RpeResult> ComputeRpe(const Trajectory& gt, const Trajectory& est, const Association& assoc,
                             const Sim3d& S_gt_est, const RpeOptions& options);

struct LogErrorResult {
  double rmse = 0;             // sqrt(mean ||xi_k||^2), xi_k = Log(Q_k^-1 T_est_k)
  double rms_translation = 0;  // sqrt(mean ||upsilon_k||^2)
  double rms_rotation = 0;     // sqrt(mean ||omega_k||^2), radians
  std::size_t count = 0;
};
// Needs a non-empty association (checked).
LogErrorResult ComputeSe3LogRmse(const Trajectory& gt, const Trajectory& est, const Association& assoc);

}  // namespace attslam::eval
