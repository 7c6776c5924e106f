#include "kernels/ba/pose_optimizer.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/internal/linearized_problem.h"

namespace attslam::kernels::ba {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using internal::Robust;

struct PoseLinearization {
  Matrix6 H = Matrix6::Zero();  // sum w rho' J' J
  Vector6 g = Vector6::Zero();  // sum w rho' J' r
  double cost = 0.0;            // 0.5 sum rho(s)
};

PoseLinearization Linearize(const CameraState& c, const std::vector<PoseObservation>& obs, const Robust& robust) {
  PoseLinearization lin;
  for (const PoseObservation& o : obs) {
    if (o.outlier) continue;
    Eigen::Vector2d r;
    PinholeModel::CameraJacobian J;
    PinholeModel::Linearize(c, o.p_w, o.uv, &r, &J, nullptr);
    const double iw = o.information * o.weight;
    const double s = iw * r.squaredNorm();
    const double w = iw * robust.Weight(s);
    lin.H.noalias() += w * J.transpose() * J;
    lin.g.noalias() += w * J.transpose() * r;
    lin.cost += robust.Rho(s);
  }
  lin.cost *= 0.5;
  return lin;
}

double Cost(const CameraState& c, const std::vector<PoseObservation>& obs, const Robust& robust) {
  double cost = 0.0;
  for (const PoseObservation& o : obs) {
    if (o.outlier) continue;
    Eigen::Vector2d r;
    PinholeModel::Residual(c, o.p_w, o.uv, &r);
    cost += robust.Rho(o.information * o.weight * r.squaredNorm());
  }
  cost *= 0.5;
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

// Up to `iterations` LM trials (the strategy of kernels/ba/solver_options.h) from x; returns the trials run and
// leaves in *lin the linearisation at the returned x.
int RunPoseLm(const PoseOptimizerOptions& o, const std::vector<PoseObservation>& obs, const Robust& robust,
              int iterations, CameraState* x, PoseLinearization* lin) {
  double radius = o.initial_trust_region_radius, nu = 2.0;
  *lin = Linearize(*x, obs, robust);
  int trials = 0;
  while (trials < iterations) {
    if (lin->g.cwiseAbs().maxCoeff() <= o.gradient_tolerance) break;
    ++trials;
    Matrix6 A = lin->H;
    for (int i = 0; i < 6; ++i) A(i, i) += std::clamp(lin->H(i, i), o.min_lm_diagonal, o.max_lm_diagonal) / radius;
    const Eigen::LLT<Matrix6> llt(A);
    Vector6 delta = Vector6::Zero();
    bool valid = llt.info() == Eigen::Success;
    if (valid) {
      delta = -llt.solve(lin->g);
      valid = delta.allFinite();
    }
    if (!valid) {
      radius /= nu;
      nu *= 2.0;
      continue;
    }
    CameraState cand;
    PinholeModel::Plus(*x, delta.data(), &cand);
    const double cand_cost = Cost(cand, obs, robust);
    const double x_norm = std::sqrt(LogSO3(x->q).squaredNorm() + x->t.squaredNorm());
    if (delta.norm() <= o.parameter_tolerance * (x_norm + o.parameter_tolerance)) break;
    const double change = lin->cost - cand_cost;
    if (std::isfinite(cand_cost) && std::abs(change) <= o.function_tolerance * lin->cost) break;
    const double model_decrease = -delta.dot(lin->g) - 0.5 * delta.dot(lin->H * delta);
    const double rho = model_decrease > 0.0 ? change / model_decrease : 0.0;
    if (std::isfinite(cand_cost) && rho > 1e-3) {
      *x = cand;
      *lin = Linearize(*x, obs, robust);
      const double q = 2.0 * rho - 1.0;
      radius = radius / std::max(1.0 / 3.0, 1.0 - q * q * q);
      nu = 2.0;
    } else {
      radius /= nu;
      nu *= 2.0;
    }
  }
  return trials;
}

}  // namespace

Status PoseOptimizerOptions::Validate() const {
  auto bad = [](const char* field, const std::string& expected) {
    return Status::InvalidArgument(std::string("PoseOptimizerOptions.") + field + ": expected " + expected);
  };
  if (rounds < 1) return bad("rounds", ">= 1, got " + std::to_string(rounds));
  if (iterations_per_round < 0) return bad("iterations_per_round", ">= 0");
  if (!(chi2_threshold > 0.0)) return bad("chi2_threshold", "> 0");
  if (!std::isfinite(huber_delta)) return bad("huber_delta", "a finite value");
  if (robust_rounds < 0) return bad("robust_rounds", ">= 0");
  if (min_inliers < 0) return bad("min_inliers", ">= 0");
  if (!(function_tolerance >= 0.0) || !(gradient_tolerance >= 0.0) || !(parameter_tolerance >= 0.0)) {
    return bad("function/gradient/parameter_tolerance", ">= 0");
  }
  if (!(initial_trust_region_radius > 0.0)) return bad("initial_trust_region_radius", "> 0");
  if (!(min_lm_diagonal >= 0.0) || !(max_lm_diagonal >= min_lm_diagonal)) {
    return bad("min_lm_diagonal / max_lm_diagonal", "0 <= min <= max");
  }
  return Status::Ok();
}

Result<PoseOptimizerResult> OptimizePose(const PoseOptimizerOptions& o, Camera* camera,
                                         std::vector<PoseObservation>* observations) {
  ATTSLAM_CHECK(camera != nullptr && observations != nullptr);
  ATTSLAM_RETURN_IF_ERROR(o.Validate());
  // Validated in place (tracking calls this every frame: no allocation on the success path).
  if (observations->empty()) return Status::InvalidArgument("pose optimisation: no observations");
  const auto& k = camera->intrinsics;
  if (!(std::isfinite(k[0]) && std::isfinite(k[1]) && std::isfinite(k[2]) && std::isfinite(k[3]) && k[0] > 0 &&
        k[1] > 0)) {
    return Status::InvalidArgument("pose optimisation: intrinsics (fx, fy, cx, cy) must be finite with fx, fy > 0");
  }
  if (!camera->t_c_w.allFinite() || !camera->q_c_w.coeffs().allFinite() || camera->q_c_w.norm() < 1e-12) {
    return Status::InvalidArgument("pose optimisation: the initial pose is not finite");
  }
  for (std::size_t i = 0; i < observations->size(); ++i) {
    const PoseObservation& po = (*observations)[i];
    if (!po.p_w.allFinite() || !po.uv.allFinite()) {
      return Status::InvalidArgument("pose optimisation: observation " + std::to_string(i) + ": not finite");
    }
    if (!(po.information > 0) || !std::isfinite(po.information)) {
      return Status::InvalidArgument("pose optimisation: observation " + std::to_string(i) +
                                     ": information must be finite and > 0");
    }
    if (!(po.weight >= 0) || !std::isfinite(po.weight)) {
      return Status::InvalidArgument("pose optimisation: observation " + std::to_string(i) +
                                     ": weight must be finite and >= 0");
    }
  }
  std::vector<PoseObservation>& obs = *observations;
  const CameraState initial = CameraState::From(*camera);
  CameraState x = initial;
  PoseOptimizerResult res;
  PoseLinearization lin;
  for (int round = 0; round < o.rounds; ++round) {
    x = initial;  // ORB-SLAM restarts every round from the initial pose, with the new classification
    const Robust robust{round < o.robust_rounds ? o.huber_delta : 0.0};
    res.iterations += RunPoseLm(o, obs, robust, o.iterations_per_round, &x, &lin);
    if (round == 0) res.initial_cost = Cost(initial, obs, robust);
    res.final_cost = lin.cost;
    ++res.rounds_run;
    if (round + 1 == o.rounds) break;  // the Hessian belongs to the observations of the last round
    int inliers = 0;
    for (PoseObservation& ob : obs) {
      Eigen::Vector2d r;
      const double depth = PinholeModel::Residual(x, ob.p_w, ob.uv, &r);
      ob.outlier = !(ob.information * r.squaredNorm() <= o.chi2_threshold) || !(depth > 0.0);
      inliers += ob.outlier ? 0 : 1;
    }
    if (inliers < o.min_inliers) {
      res.message = "stopped after round " + std::to_string(round + 1) + ": " + std::to_string(inliers) +
                    " inliers < min_inliers " + std::to_string(o.min_inliers);
      // Re-linearise on the reduced set so that the Hessian matches the observations flagged as inliers.
      lin = Linearize(x, obs, Robust{round + 1 < o.robust_rounds ? o.huber_delta : 0.0});
      break;
    }
  }
  // Final classification at the returned pose (what the tracker keeps); the Hessian is that of the last round.
  res.hessian = lin.H;
  for (PoseObservation& ob : obs) {
    Eigen::Vector2d r;
    const double depth = PinholeModel::Residual(x, ob.p_w, ob.uv, &r);
    ob.outlier = !(ob.information * r.squaredNorm() <= o.chi2_threshold) || !(depth > 0.0);
    (ob.outlier ? res.num_outliers : res.num_inliers)++;
  }
  const Eigen::LLT<Matrix6> llt(res.hessian);
  if (llt.info() == Eigen::Success && llt.matrixLLT().diagonal().allFinite()) {
    res.covariance = llt.solve(Matrix6::Identity());
    res.covariance = 0.5 * (res.covariance + res.covariance.transpose()).eval();
    res.log_det_covariance = -2.0 * llt.matrixLLT().diagonal().array().log().sum();  // log|H^-1| = -log|H|
    res.covariance_valid = true;
  } else if (res.message.empty()) {
    res.message = "the pose Hessian is not positive definite (too few or degenerate inliers)";
  }
  x.WriteTo(camera);
  return res;
}

}  // namespace attslam::kernels::ba
