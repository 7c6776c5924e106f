#include "runtime/eval/evaluate.h"

#include <cmath>
#include <string>

#include "kernels/common/format.h"

namespace attslam::eval {

Status EvalOptions::Validate() const {
  if (!std::isfinite(max_dt_s) || max_dt_s < 0) {
    return Status::InvalidArgument("max_dt: must be a finite number >= 0 s, got " + MessageNumber(max_dt_s));
  }
  if (!std::isfinite(offset_s) || std::abs(offset_s) > kMaxAbsOffsetS) {
    return Status::InvalidArgument("offset: must be a finite number of seconds within +-" +
                                   MessageNumber(kMaxAbsOffsetS) + ", got " + MessageNumber(offset_s));
  }
  if (rpe.unit == DeltaUnit::kFrames && (!(rpe.delta >= 1) || rpe.delta != std::floor(rpe.delta))) {
    return Status::InvalidArgument("delta: must be a whole number of frames >= 1, got " + MessageNumber(rpe.delta));
  }
  if (rpe.unit == DeltaUnit::kMetres && (!std::isfinite(rpe.delta) || !(rpe.delta > 0))) {
    return Status::InvalidArgument("delta: must be a length > 0 m, got " + MessageNumber(rpe.delta));
  }
  if (scale_windows) ATTSLAM_RETURN_IF_ERROR(scale_windows->Validate());
  return Status::Ok();
}

Result<EvalReport> Evaluate(const Trajectory& gt_in, const Trajectory& est, const EvalOptions& options) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  EvalReport report;
  Trajectory gt_camera;
  const Trajectory* gt = &gt_in;
  if (options.gt_T_b_c) {
    gt_camera = BodyToCamera(gt_in, *options.gt_T_b_c);
    gt = &gt_camera;
    report.gt_converted_to_camera = true;
  }
  ATTSLAM_ASSIGN_OR_RETURN(report.association,
                           Associate(*gt, est, options.pairing, options.max_dt_s, options.offset_s));
  ATTSLAM_ASSIGN_OR_RETURN(report.alignment, AlignTrajectories(*gt, est, report.association, options.alignment));
  report.ate = ComputeAte(*gt, est, report.association, report.alignment.S_gt_est);
  ATTSLAM_ASSIGN_OR_RETURN(report.rpe,
                           ComputeRpe(*gt, est, report.association, report.alignment.S_gt_est, options.rpe));
  report.log_error = ComputeSe3LogRmse(*gt, est, report.association);
  if (options.scale_windows) {
    ATTSLAM_ASSIGN_OR_RETURN(report.scale_drift,
                             ComputeScaleDrift(*gt, est, report.association, *options.scale_windows));
  }
  return report;
}

}  // namespace attslam::eval
