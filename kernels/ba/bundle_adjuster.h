// Sparse weighted bundle adjustment: Levenberg-Marquardt over camera blocks and 3-D points, with the points
// eliminated by the Schur complement.
//
// Problem, residuals, weights and parameter updates: kernels/ba/problem.h. Options, trust-region strategy and
// tolerances (Ceres's): kernels/ba/solver_options.h.
//
// Each iteration, in parallel over points (TBB, one accumulator per worker thread, no locks):
//   linearise the point's observations (analytic Jacobians, IRLS weights), form V_j, g_j, W_a = J_a' J_j, and add
//     S_aa += J_a' J_a - W_a V^-1 W_a',  S_ab -= W_a V^-1 W_b',  b_a += W_a V^-1 g_j       (V = V_j + D_j)
//   solve S dc = b - g_c with a dense LLT (small S) or CHOLMOD (large S, symbolic analysis reused),
//   back-substitute dp_j = -V^-1 (g_j + sum_a W_a' dc_a).
// The block sizes <2,3,6> (pinhole) and <2,3,9> (BAL) are compiled in; SolverOptions::force_dynamic_block_sizes
// runs the same code with run-time sizes.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <memory>
#include <vector>

#include "kernels/ba/problem.h"
#include "kernels/ba/solver_options.h"
#include "kernels/common/status.h"

namespace attslam::kernels::ba {

namespace internal {
struct Workspace;
}

// Optimises `problem` in place (cameras and points; outlier flags are not changed). Errors: invalid options or
// problem (named), no free parameter, a non-finite initial cost. A reduced system that stays not positive definite
// is not an error: it ends the solve with Termination::kNumericalFailure and the last good estimate.
Result<SolverSummary> Solve(const SolverOptions& options, Problem* problem);

// Classifies every observation (outliers included, so they can come back) on the unweighted chi^2
// e = info |r|^2 at the current estimate: outlier when e > chi2_threshold or the point is not in front of the
// camera. Returns the number of outliers.
int ClassifyOutliers(double chi2_threshold, Problem* problem);

// ORB-SLAM's local bundle adjustment schedule (Optimizer::LocalBundleAdjustment), the one local mapping runs and
// bench/ba times:
//   1. `first_iterations` with the Huber kernel (huber_delta), then every observation classified (outliers out);
//   2. unless `interrupt` is raised or second_iterations == 0: `second_iterations` without the kernel on the
//      inliers, then classified again.
// `interrupt` (may be null: never) is read once, between the stages, with relaxed ordering: tracking's request to
// stop a running BA (ORB-SLAM's mbAbortBA, checked there at the same place). It orders no data, so a request seen
// one check late costs one more stage, nothing else.
// Errors: invalid options, and a failed first stage (nothing is changed then). A failed second stage is not an
// error: the problem keeps the first stage's estimate and outlier flags (Solve changes nothing when it fails),
// the summary says why in `second_status`. The initial two-view BA of a map is the same schedule with one stage
// (second_iterations = 0).
struct LocalBaOptions {
  SolverOptions solver;  // its huber_delta and max_iterations are set per stage
  int first_iterations = 5;
  int second_iterations = 10;
  double huber_delta = 2.447651936;  // sqrt(5.991)
  double chi2_threshold = 5.991;     // 2 DoF, 95 %
  Status Validate() const;
};
enum class SecondStage {
  kRan,          // `second` holds its summary (its own termination may still be a numerical failure)
  kSkipped,      // second_iterations == 0
  kInterrupted,  // the interrupt was raised after the first stage
  kFailed,       // Solve returned an error (e.g. no free parameter left among the inliers): see second_status
};
struct LocalBaSummary {
  SolverSummary first, second;
  int outliers_after_first = 0;
  int outliers_final = 0;  // == outliers_after_first unless the second stage ran
  SecondStage second_stage = SecondStage::kRan;
  Status second_status;  // the error when second_stage == kFailed, Ok otherwise
};
Result<LocalBaSummary> RunLocalBundleAdjustment(const LocalBaOptions& options, Problem* problem,
                                                const std::atomic<bool>* interrupt = nullptr);

// Marginal covariance of camera blocks at the current estimate: the C x C block of S^-1, S the undamped reduced
// camera system (the cameras' information with every point marginalised; IRLS weights of options.huber_delta).
// Solved from the Cholesky factor of S for the C unit vectors of each block; the full inverse is never formed.
// The covariance is in the camera's tangent space (problem.h). kNumerical when S is not positive definite, e.g.
// when no camera is fixed (gauge freedom).
struct MarginalCovariance {
  int camera = -1;
  Eigen::MatrixXd covariance;  // C x C
  double log_det = 0.0;        // log |covariance|, from its Cholesky factor
};
struct MarginalCovariances {
  std::vector<MarginalCovariance> blocks;
  double log_det_information = 0.0;  // log |S| of all free cameras, from the factor of S
};
Result<MarginalCovariances> ComputeMarginalCovariances(const SolverOptions& options, const Problem& problem,
                                                       const std::vector<int>& cameras);

// The same operations on an object that keeps its buffers (Jacobians, per-point blocks, reduced systems, the
// thread arena) from one call to the next: what a mapping thread that runs local BA after local BA should hold.
// The free functions above use a fresh one per call. Not thread-safe: one BundleAdjuster per thread.
class BundleAdjuster {
 public:
  BundleAdjuster();
  ~BundleAdjuster();
  BundleAdjuster(BundleAdjuster&&) noexcept;
  BundleAdjuster& operator=(BundleAdjuster&&) noexcept;

  Result<SolverSummary> Solve(const SolverOptions& options, Problem* problem);
  Result<LocalBaSummary> RunLocalBundleAdjustment(const LocalBaOptions& options, Problem* problem,
                                                  const std::atomic<bool>* interrupt = nullptr);
  Result<MarginalCovariances> ComputeMarginalCovariances(const SolverOptions& options, const Problem& problem,
                                                         const std::vector<int>& cameras);
  Result<Eigen::VectorXd> ComputeDampedStep(const SolverOptions& options, const Problem& problem, double radius);

 private:
  std::unique_ptr<internal::Workspace> ws_;
};

// One damped step at the current estimate for a given trust region radius, as the solver computes it: free
// camera blocks in camera order, then 3 entries per free observed point in point order. For tests and tools.
Result<Eigen::VectorXd> ComputeDampedStep(const SolverOptions& options, const Problem& problem, double radius);

}  // namespace attslam::kernels::ba
