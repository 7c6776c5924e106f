#include "runtime/eval/metrics.h"

#include <cmath>
#include <string>

#include "kernels/common/format.h"

namespace attslam::eval {

namespace {

void CheckAssociation(const Trajectory& gt, const Trajectory& est, const Association& assoc) {
  ATTSLAM_CHECK(!assoc.pairs.empty());
  for (const PosePair& p : assoc.pairs) {
    ATTSLAM_CHECK(p.gt < gt.size());
    ATTSLAM_CHECK(p.est < est.size());
  }
}

// Marks along the path of `poses` (see ComputeRpe); returns the marked positions.
std::vector<std::size_t> PathMarks(const std::vector<SE3d>& poses, double delta, double* path_length) {
  std::vector<std::size_t> marks;
  double since_mark = 0;
  *path_length = 0;
  for (std::size_t k = 1; k < poses.size(); ++k) {
    const double step = (poses[k].translation() - poses[k - 1].translation()).norm();
    since_mark += step;
    *path_length += step;
    if (since_mark >= delta) {
      marks.push_back(k);
      since_mark = 0;
    }
  }
  return marks;
}

}  // namespace

Trajectory BodyToCamera(const Trajectory& body, const SE3d& T_b_c) {
  Trajectory cam = body;
  cam.frame = "camera";
  for (StampedPose& p : cam.poses) p.T_w_x = p.T_w_x * T_b_c;
  return cam;
}

AteResult ComputeAte(const Trajectory& gt, const Trajectory& est, const Association& assoc, const Sim3d& S_gt_est) {
  CheckAssociation(gt, est, assoc);
  AteResult r;
  r.errors.reserve(assoc.size());
  for (const PosePair& p : assoc.pairs) {
    const Eigen::Vector3d aligned = S_gt_est * est.poses[p.est].T_w_x.translation();
    r.errors.push_back((gt.poses[p.gt].T_w_x.translation() - aligned).norm());
  }
  r.translation = ComputeStats(r.errors);
  return r;
}

std::string_view DeltaUnitName(DeltaUnit unit) {
  switch (unit) {
    case DeltaUnit::kFrames:
      return "frames";
    case DeltaUnit::kMetres:
      return "m";
  }
  return "?";
}

Result<DeltaUnit> ParseDeltaUnit(std::string_view name) {
  if (name == "frames" || name == "f") return DeltaUnit::kFrames;
  if (name == "m" || name == "metres" || name == "meters") return DeltaUnit::kMetres;
  return Status::InvalidArgument("delta-unit: expected frames or m, got '" + std::string(name) + "'");
}

Result<RpeResult> ComputeRpe(const Trajectory& gt, const Trajectory& est, const Association& assoc,
                             const Sim3d& S_gt_est, const RpeOptions& options) {
  CheckAssociation(gt, est, assoc);
  const std::size_t n = assoc.size();
  std::vector<SE3d> Q, P;
  Q.reserve(n);
  P.reserve(n);
  for (const PosePair& p : assoc.pairs) {
    Q.push_back(gt.poses[p.gt].T_w_x);
    P.push_back(S_gt_est * est.poses[p.est].T_w_x);
  }

  RpeResult r;
  if (options.unit == DeltaUnit::kFrames) {
    if (!(options.delta >= 1) || options.delta != std::floor(options.delta) || options.delta > 1e15) {
      return Status::InvalidArgument("delta: expected a whole number of frames >= 1, got " +
                                     MessageNumber(options.delta));
    }
    const auto d = static_cast<std::size_t>(options.delta);
    for (std::size_t i = 0; i + d < n; i += d) r.pairs.emplace_back(i, i + d);
    if (r.pairs.empty()) {
      return Status::OutOfRange("delta " + MessageNumber(options.delta) + " frames gives no pose pair: only " +
                                std::to_string(n) + " associated poses");
    }
  } else {
    if (!(options.delta > 0) || !std::isfinite(options.delta)) {
      return Status::InvalidArgument("delta: expected a length > 0 m, got " + MessageNumber(options.delta));
    }
    double path_length = 0;
    const std::vector<std::size_t> marks =
        PathMarks(options.path_from == PathFrom::kGroundTruth ? Q : P, options.delta, &path_length);
    for (std::size_t m = 0; m + 1 < marks.size(); ++m) r.pairs.emplace_back(marks[m], marks[m + 1]);
    if (r.pairs.empty()) {
      return Status::OutOfRange("delta " + MessageNumber(options.delta) + " m gives no pose pair: the " +
                                (options.path_from == PathFrom::kGroundTruth ? "ground truth" : "estimate") +
                                " path is " + MessageNumber(path_length) + " m long");
    }
  }

  std::vector<double> trans, rot;
  trans.reserve(r.pairs.size());
  rot.reserve(r.pairs.size());
  for (const auto& [i, j] : r.pairs) {
    const SE3d E = (Q[i].inverse() * Q[j]).inverse() * (P[i].inverse() * P[j]);
    trans.push_back(E.translation().norm());
    rot.push_back(LogSO3(E.unit_quaternion()).norm());
  }
  r.translation = ComputeStats(trans);
  r.rotation = ComputeStats(rot);
  return r;
}

LogErrorResult ComputeSe3LogRmse(const Trajectory& gt, const Trajectory& est, const Association& assoc) {
  CheckAssociation(gt, est, assoc);
  double sum = 0, sum_t = 0, sum_r = 0;
  for (const PosePair& p : assoc.pairs) {
    const Vector6d xi = (gt.poses[p.gt].T_w_x.inverse() * est.poses[p.est].T_w_x).Log();
    sum += xi.squaredNorm();
    sum_t += xi.head<3>().squaredNorm();
    sum_r += xi.tail<3>().squaredNorm();
  }
  LogErrorResult r;
  r.count = assoc.size();
  const double n = static_cast<double>(r.count);
  r.rmse = std::sqrt(sum / n);
  r.rms_translation = std::sqrt(sum_t / n);
  r.rms_rotation = std::sqrt(sum_r / n);
  return r;
}

}  // namespace attslam::eval
