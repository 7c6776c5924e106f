// The whole evaluation of one estimate against its ground truth, as `attslam eval` runs it:
//   (1) optionally move the ground truth from the body to the camera frame (T_w_c = T_w_b T_b_c),
//   (2) associate (by time or by index), (3) align (none | se3 | sim3, Umeyama on the associated positions),
//   (4) ATE and RPE on the aligned estimate, and the SE(3) log RMSE on the raw one;
//   (5) when asked, the scale drift: a Sim(3) per sliding time window (scale_drift.h).
#pragma once

#include <optional>

#include "kernels/common/status.h"
#include "runtime/core/lie.h"
#include "runtime/core/trajectory.h"
#include "runtime/eval/alignment.h"
#include "runtime/eval/association.h"
#include "runtime/eval/metrics.h"
#include "runtime/eval/scale_drift.h"

namespace attslam::eval {

struct EvalOptions {
  Pairing pairing = Pairing::kByTime;
  double max_dt_s = kDefaultMaxDtS;        // for Pairing::kByTime
  double offset_s = 0;                     // for Pairing::kByTime: added to the estimate's stamps (evo's t_offset)
  Alignment alignment = Alignment::kSim3;  // monocular SLAM: the scale is unobservable
  RpeOptions rpe;
  std::optional<SE3d> gt_T_b_c;  // when set, the ground truth is of the body and is moved to this camera
  std::optional<ScaleDriftOptions> scale_windows;  // when set, EvalReport::scale_drift is computed

  Status Validate() const;  // names the field: "max_dt: must be a finite number >= 0 s, got -1", "offset: ..."
};

struct EvalReport {
  Association association;
  AlignmentResult alignment;
  AteResult ate;
  RpeResult rpe;
  LogErrorResult log_error;
  std::optional<ScaleDriftResult> scale_drift;
  bool gt_converted_to_camera = false;
};

// Errors come from the steps, each with the files named: association (empty, no overlap), alignment (too few
// pairs, degenerate), RPE (delta too long).
Result<EvalReport> Evaluate(const Trajectory& gt, const Trajectory& est, const EvalOptions& options);

}  // namespace attslam::eval
