// Scale drift of a monocular estimate: a Sim(3) fitted per sliding time window against the ground truth.
//
// A monocular map has one arbitrary scale; a run that keeps a consistent map keeps it, a run whose scale drifts or
// jumps (a take-off after a stand-still, a re-initialisation that silently starts over) does not, even when its
// trajectory looks right piece by piece. A global Sim(3) hides this inside the ATE; per window it is explicit:
//   windows [t0 + k step, t0 + k step + length) over the estimate's paired stamps (t0 the first one);
//   per window, the Umeyama Sim(3) of its estimate positions onto the ground truth's: scale s_w and RMSE;
//   a window counts when its ground-truth path (sum of |p_k - p_k-1| over its pairs in time order) is at least
//   min_path_m and it has min_pairs pairs: a stand-still window has no scale to measure.
//   drift ratio = max s_w / min s_w over the counted windows (1 for a single one; none without any).
// s_w maps the estimate's units to the ground truth's metres, so a map that shrinks 8x shows s_w growing 8x.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/core/trajectory.h"
#include "runtime/eval/association.h"

namespace attslam::eval {

struct ScaleDriftOptions {
  double window_s = 10;    // window length
  double step_s = 5;       // start-to-start distance (half a window: sliding)
  double min_path_m = 1;   // ground-truth path a window needs to count
  std::size_t min_pairs = 10;
  Status Validate() const;  // window_s > 0, 0 < step_s, min_path_m >= 0, min_pairs >= 3
};

struct ScaleWindow {
  double start_s = 0;  // from the first paired estimate stamp
  double end_s = 0;
  std::size_t pairs = 0;
  double gt_path_m = 0;
  bool counted = false;  // path and pairs enough, and the fit was not degenerate
  double scale = 0;      // s_w (0 when not fitted)
  double rmse_m = 0;     // of the window's own Sim(3) fit
};

struct ScaleDriftResult {
  std::vector<ScaleWindow> windows;  // every window holding at least one pair, in time order
  std::size_t counted = 0;
  double min_scale = 0, max_scale = 0;
  std::optional<double> ratio;  // max / min over the counted windows
  std::size_t worst_low = 0, worst_high = 0;  // indices into windows of min_scale and max_scale
};

// Needs a non-empty association valid for gt and est (checked). Pairs are ordered by the estimate's stamps first,
// so the association's order does not matter.
Result<ScaleDriftResult> ComputeScaleDrift(const Trajectory& gt, const Trajectory& est, const Association& assoc,
                                           const ScaleDriftOptions& options = {});

}  // namespace attslam::eval
