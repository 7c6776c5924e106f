#include "runtime/eval/scale_drift.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "runtime/eval/alignment.h"

namespace attslam::eval {

Status ScaleDriftOptions::Validate() const {
  if (!(std::isfinite(window_s) && window_s > 0)) {
    return Status::InvalidArgument("scale windows: length must be > 0 s, got " + std::to_string(window_s));
  }
  if (!(std::isfinite(step_s) && step_s > 0)) {
    return Status::InvalidArgument("scale windows: step must be > 0 s, got " + std::to_string(step_s));
  }
  if (!(std::isfinite(min_path_m) && min_path_m >= 0)) {
    return Status::InvalidArgument("scale windows: minimum path must be >= 0 m, got " + std::to_string(min_path_m));
  }
  if (min_pairs < 3) return Status::InvalidArgument("scale windows: minimum pairs must be >= 3 (a Sim(3) fit)");
  return Status::Ok();
}

Result<ScaleDriftResult> ComputeScaleDrift(const Trajectory& gt, const Trajectory& est, const Association& assoc,
                                           const ScaleDriftOptions& options) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  ATTSLAM_CHECK(!assoc.pairs.empty());
  std::vector<PosePair> pairs = assoc.pairs;
  for (const PosePair& p : pairs) ATTSLAM_CHECK(p.gt < gt.size() && p.est < est.size());
  std::stable_sort(pairs.begin(), pairs.end(), [&est](const PosePair& a, const PosePair& b) {
    return est.poses[a.est].t_ns < est.poses[b.est].t_ns;
  });
  const TimestampNs t0 = est.poses[pairs.front().est].t_ns;
  const double last_s = NsToSeconds(est.poses[pairs.back().est].t_ns - t0);

  ScaleDriftResult out;
  std::size_t first = 0;  // first pair at or after the window's start (starts only move forward)
  for (int k = 0;; ++k) {
    const double start = k * options.step_s;
    if (start > last_s) break;
    const double end = start + options.window_s;
    while (first < pairs.size() && NsToSeconds(est.poses[pairs[first].est].t_ns - t0) < start) ++first;
    std::size_t stop = first;
    while (stop < pairs.size() && NsToSeconds(est.poses[pairs[stop].est].t_ns - t0) < end) ++stop;
    if (stop == first) continue;
    ScaleWindow w;
    w.start_s = start;
    w.end_s = end;
    w.pairs = stop - first;
    Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(w.pairs)), dst(3, static_cast<Eigen::Index>(w.pairs));
    for (std::size_t i = first; i < stop; ++i) {
      const auto c = static_cast<Eigen::Index>(i - first);
      src.col(c) = est.poses[pairs[i].est].T_w_x.translation();
      dst.col(c) = gt.poses[pairs[i].gt].T_w_x.translation();
      if (i > first) w.gt_path_m += (dst.col(c) - dst.col(c - 1)).norm();
    }
    if (w.gt_path_m >= options.min_path_m && w.pairs >= options.min_pairs) {
      Result<Sim3d> S = UmeyamaAlignment(src, dst, true);
      if (S.ok() && std::isfinite(S->scale()) && S->scale() > 0) {
        w.counted = true;
        w.scale = S->scale();
        double sum2 = 0;
        for (Eigen::Index c = 0; c < src.cols(); ++c) {
          sum2 += (*S * Eigen::Vector3d(src.col(c)) - dst.col(c)).squaredNorm();
        }
        w.rmse_m = std::sqrt(sum2 / static_cast<double>(src.cols()));
      }
    }
    out.windows.push_back(w);
  }
  for (std::size_t i = 0; i < out.windows.size(); ++i) {
    const ScaleWindow& w = out.windows[i];
    if (!w.counted) continue;
    if (out.counted == 0 || w.scale < out.min_scale) {
      out.min_scale = w.scale;
      out.worst_low = i;
    }
    if (out.counted == 0 || w.scale > out.max_scale) {
      out.max_scale = w.scale;
      out.worst_high = i;
    }
    ++out.counted;
  }
  if (out.counted > 0) out.ratio = out.max_scale / out.min_scale;
  return out;
}

}  // namespace attslam::eval
