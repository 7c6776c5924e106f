#include "kernels/ba/bundle_adjuster.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/internal/linearized_problem.h"
#include "kernels/ba/internal/lm_loop.h"
#include "kernels/ba/internal/parallel.h"
#include "kernels/ba/internal/reduced_system.h"
#include "kernels/ba/internal/structure.h"
#include "kernels/ba/internal/workspace.h"

namespace attslam::kernels::ba {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// One solve (or covariance / step computation) on the workspace's storage, built in dependency order.
struct Session {
  internal::Workspace* ws = nullptr;
  const internal::ParallelExecutor* exec = nullptr;
  std::unique_ptr<internal::ReducedSystem> system;
  std::unique_ptr<internal::LinearizedProblem> problem;
  bool cholmod = false;
  Isa isa = Isa::kScalar;
  const internal::Structure& structure() const { return ws->structure; }
};

Result<std::unique_ptr<Session>> OpenSession(const SolverOptions& o, const Problem& p, bool marginal_mode,
                                             internal::Workspace* ws) {
  ATTSLAM_RETURN_IF_ERROR(o.Validate());
  ATTSLAM_RETURN_IF_ERROR(ValidateProblem(p));
  auto session = std::make_unique<Session>();
  session->ws = ws;
  int free_cameras = 0;
  for (const Camera& c : p.cameras) free_cameras += c.fixed ? 0 : 1;
  const int dim = free_cameras * CameraBlockSize(p.model);
  session->cholmod = o.linear_solver == LinearSolverType::kCholmod ||
                     (o.linear_solver == LinearSolverType::kAuto && dim > o.dense_max_dimension);
  internal::BuildStructure(p, session->cholmod, &ws->structure);
  const internal::Structure& s = ws->structure;

  std::vector<char> observed(p.cameras.size(), 0);
  for (const internal::ObservationRecord& r : s.obs) observed[r.camera] = 1;
  int observed_free_cameras = 0;
  for (int blk = 0; blk < static_cast<int>(s.block_camera.size()); ++blk) {
    observed_free_cameras += observed[s.block_camera[blk]];
  }
  if (observed_free_cameras == 0 && s.num_free_points == 0) {
    return Status::InvalidArgument("no free parameters: none of the " + std::to_string(free_cameras) +
                                   " free cameras and no free point has an active observation");
  }
  if (o.isa) {
    session->isa = *o.isa;
  } else {
    ATTSLAM_ASSIGN_OR_RETURN(session->isa, IsaFromEnvironment());
  }
  const internal::SchurKernels kernels = internal::SelectSchurKernels(session->isa);
  session->isa = kernels.isa;
  session->exec = &ws->Executor(o.num_threads);
  session->system =
      std::make_unique<internal::ReducedSystem>(s, session->exec->num_slots(), session->cholmod, &ws->slots);
  ATTSLAM_RETURN_IF_ERROR(session->system->Setup());
  session->problem =
      internal::MakeLinearizedProblem(p, ws, o, *session->exec, session->system.get(), marginal_mode, kernels);
  return session;
}

Status NonFiniteCost(const Problem& p, int obs) {
  if (obs < 0) return Status::Numerical("the initial cost is not finite (overflow of a sum of finite residuals)");
  const Observation& o = p.observations[obs];
  return Status::Numerical("the initial cost is not finite: observation " + std::to_string(obs) + " (camera " +
                           std::to_string(o.camera) + ", point " + std::to_string(o.point) +
                           ") has a non-finite residual (point at the camera centre, depth 0?)");
}

template <class Model>
int ClassifyOutliersWith(double chi2_threshold, Problem* p) {
  std::vector<CameraState> cams;
  cams.reserve(p->cameras.size());
  for (const Camera& c : p->cameras) cams.push_back(CameraState::From(c));
  int outliers = 0;
  for (Observation& o : p->observations) {
    Eigen::Vector2d r;
    const double depth = Model::Residual(cams[o.camera], p->points[o.point].p_w, o.uv, &r);
    const double chi2 = o.information * r.squaredNorm();  // unweighted: the saliency weight does not hide outliers
    o.outlier = !(chi2 <= chi2_threshold) || !(depth > 0.0);
    outliers += o.outlier ? 1 : 0;
  }
  return outliers;
}

}  // namespace

BundleAdjuster::BundleAdjuster() : ws_(std::make_unique<internal::Workspace>()) {}
BundleAdjuster::~BundleAdjuster() = default;
BundleAdjuster::BundleAdjuster(BundleAdjuster&&) noexcept = default;
BundleAdjuster& BundleAdjuster::operator=(BundleAdjuster&&) noexcept = default;

Result<SolverSummary> Solve(const SolverOptions& options, Problem* problem) {
  return BundleAdjuster().Solve(options, problem);
}
Result<LocalBaSummary> RunLocalBundleAdjustment(const LocalBaOptions& options, Problem* problem,
                                                const std::atomic<bool>* interrupt) {
  return BundleAdjuster().RunLocalBundleAdjustment(options, problem, interrupt);
}
Result<MarginalCovariances> ComputeMarginalCovariances(const SolverOptions& options, const Problem& problem,
                                                       const std::vector<int>& cameras) {
  return BundleAdjuster().ComputeMarginalCovariances(options, problem, cameras);
}
Result<Eigen::VectorXd> ComputeDampedStep(const SolverOptions& options, const Problem& problem, double radius) {
  return BundleAdjuster().ComputeDampedStep(options, problem, radius);
}

Result<SolverSummary> BundleAdjuster::Solve(const SolverOptions& options, Problem* problem) {
  ATTSLAM_CHECK(problem != nullptr);
  const auto t0 = Clock::now();
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<Session> session, OpenSession(options, *problem, false, ws_.get()));
  const internal::Structure& s = session->structure();
  SolverSummary summary;
  summary.linear_solver_used = session->cholmod ? LinearSolverType::kCholmod : LinearSolverType::kDense;
  summary.fixed_block_sizes = session->problem->fixed_block_sizes();
  summary.isa = session->isa;
  summary.num_active_observations = static_cast<int>(s.obs.size());
  summary.reduced_dimension = s.dim;
  summary.num_free_points = s.num_free_points;
  summary.timings.setup_s = Seconds(t0, Clock::now());

  const auto t1 = Clock::now();
  const double cost = session->problem->Cost();
  summary.timings.evaluate_s += Seconds(t1, Clock::now());
  if (!std::isfinite(cost)) return NonFiniteCost(*problem, session->problem->FirstNonFiniteObservation());
  internal::RunLevenbergMarquardt(options, cost, session->problem.get(), session->system.get(), &summary);
  session->problem->WriteBack(problem);
  summary.timings.total_s = Seconds(t0, Clock::now());
  return summary;
}

int ClassifyOutliers(double chi2_threshold, Problem* problem) {
  ATTSLAM_CHECK(problem != nullptr);
  return problem->model == CameraModel::kPinhole ? ClassifyOutliersWith<PinholeModel>(chi2_threshold, problem)
                                                 : ClassifyOutliersWith<BalModel>(chi2_threshold, problem);
}

Status LocalBaOptions::Validate() const {
  ATTSLAM_RETURN_IF_ERROR(solver.Validate());
  if (first_iterations < 0 || second_iterations < 0) {
    return Status::InvalidArgument("LocalBaOptions.first_iterations / second_iterations: expected >= 0, got " +
                                   std::to_string(first_iterations) + " / " + std::to_string(second_iterations));
  }
  if (!(chi2_threshold > 0.0)) {
    return Status::InvalidArgument("LocalBaOptions.chi2_threshold: expected > 0, got " +
                                   std::to_string(chi2_threshold));
  }
  if (!std::isfinite(huber_delta))
    return Status::InvalidArgument("LocalBaOptions.huber_delta: expected a finite value");
  return Status::Ok();
}

Result<LocalBaSummary> BundleAdjuster::RunLocalBundleAdjustment(const LocalBaOptions& options, Problem* problem,
                                                                 const std::atomic<bool>* interrupt) {
  ATTSLAM_CHECK(problem != nullptr);
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  LocalBaSummary out;
  SolverOptions first = options.solver;
  first.huber_delta = options.huber_delta;
  first.max_iterations = options.first_iterations;
  ATTSLAM_ASSIGN_OR_RETURN(out.first, Solve(first, problem));
  out.outliers_after_first = ClassifyOutliers(options.chi2_threshold, problem);
  out.outliers_final = out.outliers_after_first;
  if (options.second_iterations == 0) {
    out.second_stage = SecondStage::kSkipped;
    return out;
  }
  if (interrupt != nullptr && interrupt->load(std::memory_order_relaxed)) {
    out.second_stage = SecondStage::kInterrupted;
    return out;
  }
  SolverOptions second = options.solver;
  second.huber_delta = 0.0;
  second.max_iterations = options.second_iterations;
  Result<SolverSummary> s2 = Solve(second, problem);
  if (!s2.ok()) {
    // Solve fails before it writes anything back: the first stage's estimate and flags stand.
    out.second_stage = SecondStage::kFailed;
    out.second_status = s2.status().WithContext("local BA, second stage (after outlier rejection)");
    return out;
  }
  out.second = std::move(s2).value();
  out.outliers_final = ClassifyOutliers(options.chi2_threshold, problem);
  return out;
}

Result<MarginalCovariances> BundleAdjuster::ComputeMarginalCovariances(const SolverOptions& options,
                                                                       const Problem& problem,
                                                                       const std::vector<int>& cameras) {
  for (int c : cameras) {
    if (c < 0 || c >= static_cast<int>(problem.cameras.size())) {
      return Status::InvalidArgument("covariance: camera index " + std::to_string(c) + " out of range [0, " +
                                     std::to_string(problem.cameras.size()) + ")");
    }
    if (problem.cameras[c].fixed) {
      return Status::InvalidArgument("covariance: camera " + std::to_string(c) + " is fixed: it has no covariance");
    }
  }
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<Session> session, OpenSession(options, problem, true, ws_.get()));
  const internal::Structure& s = session->structure();
  if (!std::isfinite(session->problem->Cost())) {
    return NonFiniteCost(problem, session->problem->FirstNonFiniteObservation());
  }
  // radius = +inf: no damping, S is the cameras' information with the points marginalised.
  const double kNoDamping = std::numeric_limits<double>::infinity();
  ATTSLAM_RETURN_IF_ERROR(session->problem->LinearizeAndEliminate(kNoDamping).WithContext("covariance"));
  Status st = session->system->Factorize();
  if (!st.ok()) {
    return st.WithContext("covariance (is the gauge fixed? monocular BA needs two fixed cameras, or one and a scale)");
  }
  const int C = s.cam_dim;
  const int k = static_cast<int>(cameras.size());
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(s.dim, static_cast<Eigen::Index>(C) * k);
  for (int i = 0; i < k; ++i) {
    E.block(static_cast<Eigen::Index>(s.cam_block[cameras[i]]) * C, static_cast<Eigen::Index>(i) * C, C, C)
        .setIdentity();
  }
  Eigen::MatrixXd X;
  ATTSLAM_RETURN_IF_ERROR(session->system->Solve(E, &X));
  MarginalCovariances out;
  out.log_det_information = session->system->LogDeterminant();
  for (int i = 0; i < k; ++i) {
    MarginalCovariance mc;
    mc.camera = cameras[i];
    const Eigen::MatrixXd blk =
        X.block(static_cast<Eigen::Index>(s.cam_block[cameras[i]]) * C, static_cast<Eigen::Index>(i) * C, C, C);
    mc.covariance = 0.5 * (blk + blk.transpose());
    const Eigen::LLT<Eigen::MatrixXd> llt(mc.covariance);
    if (llt.info() != Eigen::Success) {
      return Status::Numerical("covariance of camera " + std::to_string(cameras[i]) + " is not positive definite");
    }
    mc.log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    out.blocks.push_back(std::move(mc));
  }
  return out;
}

Result<Eigen::VectorXd> BundleAdjuster::ComputeDampedStep(const SolverOptions& options, const Problem& problem,
                                                          double radius) {
  if (!(radius > 0.0)) return Status::InvalidArgument("ComputeDampedStep: radius must be > 0");
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<Session> session, OpenSession(options, problem, false, ws_.get()));
  ATTSLAM_RETURN_IF_ERROR(session->problem->LinearizeAndEliminate(radius));
  ATTSLAM_RETURN_IF_ERROR(session->system->Factorize());
  Eigen::MatrixXd dc;
  ATTSLAM_RETURN_IF_ERROR(session->system->Solve(session->system->b(), &dc));
  session->problem->BackSubstitute(dc.col(0));
  return session->problem->FullStep();
}

}  // namespace attslam::kernels::ba
