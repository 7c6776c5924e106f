// Options and result of the Levenberg-Marquardt bundle adjuster (kernels/ba/bundle_adjuster.h).
//
// The trust-region strategy is Ceres's Levenberg-Marquardt with Nielsen's damping update, so that the same
// tolerances mean the same thing in both and benches compare like with like:
//   solve (H + D / radius) delta = -g,   H = J' W J,  g = J' W r,  D = clamp(diag(H), min_lm_diagonal, max_lm_diagonal)
//   rho = (cost(x) - cost(x + delta)) / (model decrease)         model decrease = 0.5 delta' (-g + D delta / radius)
//   rho > min_relative_decrease: accept, radius /= max(1/3, 1 - (2 rho - 1)^3), nu = 2
//   otherwise:                   reject, radius /= nu, nu *= 2
// An iteration is one trial step (accepted or not), as Ceres counts them.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/common/status.h"

namespace attslam::kernels::ba {

// How the reduced camera system S delta_c = b is solved.
enum class LinearSolverType {
  kAuto,     // dense when the reduced system has at most dense_max_dimension rows, else CHOLMOD
  kDense,    // Eigen LLT of the dense S
  kCholmod,  // CHOLMOD sparse Cholesky of the block-sparse S; symbolic analysis once per Solve, reused
};

std::string_view LinearSolverTypeName(LinearSolverType type);
Result<LinearSolverType> ParseLinearSolverType(std::string_view name);  // "auto", "dense", "cholmod"

struct SolverOptions {
  int max_iterations = 50;
  // Convergence, Ceres's defaults and meaning:
  double function_tolerance = 1e-6;   // |cost change| <= tol * cost
  double gradient_tolerance = 1e-10;  // max |g_i| <= tol
  double parameter_tolerance = 1e-8;  // |delta| <= tol * (|x| + tol)
  // Trust region (radius = 1 / lambda of Marquardt's damping lambda diag(H)).
  double initial_trust_region_radius = 1e4;
  double max_trust_region_radius = 1e16;
  double min_trust_region_radius = 1e-32;
  double min_relative_decrease = 1e-3;
  double min_lm_diagonal = 1e-6;
  double max_lm_diagonal = 1e32;
  int max_consecutive_invalid_steps = 5;  // linear solves that fail (not positive definite, non-finite)

  // Huber threshold delta on sqrt(s) (s = w info |r|^2); <= 0: no robust kernel. ORB-SLAM: sqrt(5.991).
  double huber_delta = 0.0;

  LinearSolverType linear_solver = LinearSolverType::kAuto;
  int dense_max_dimension = 1000;  // kAuto: the largest reduced system solved densely

  int num_threads = 1;                     // TBB threads for linearisation, Schur complement, cost
  bool force_dynamic_block_sizes = false;  // use the Eigen::Dynamic eliminator instead of <2,3,6> / <2,3,9>
  bool log_iterations = false;             // fill SolverSummary::iterations_log
  // Instruction set of the Schur elimination kernels; unset: ATTSLAM_ISA if set, else the best this CPU runs.
  std::optional<Isa> isa;

  // Names the first bad field: "SolverOptions.num_threads: expected >= 1, got 0".
  Status Validate() const;
};

enum class Termination {
  kFunctionTolerance,     // converged
  kGradientTolerance,     // converged
  kParameterTolerance,    // converged
  kMinTrustRegionRadius,  // converged in Ceres's sense: no step of any size decreases the cost
  kMaxIterations,         // stopped, not converged
  kNumericalFailure,      // the reduced system stayed not positive definite / non-finite; x is the last good iterate
};

std::string_view TerminationName(Termination t);
inline bool IsConverged(Termination t) {
  return t == Termination::kFunctionTolerance || t == Termination::kGradientTolerance ||
         t == Termination::kParameterTolerance || t == Termination::kMinTrustRegionRadius;
}

struct IterationLog {
  int iteration = 0;
  double cost = 0.0;         // cost after the iteration (unchanged when rejected)
  double cost_change = 0.0;  // cost(x) - cost(x + delta) of the trial
  double gradient_max_norm = 0.0;
  double step_norm = 0.0;
  double relative_decrease = 0.0;
  double trust_region_radius = 0.0;  // radius used for the trial
  bool step_accepted = false;
  double time_s = 0.0;
};

struct SolverTimings {
  double total_s = 0.0;
  double setup_s = 0.0;      // structure, symbolic analysis
  double linearize_s = 0.0;  // residuals, Jacobians, Schur complement (fused on the first trial of a linearisation)
  double solve_s = 0.0;      // reduced camera system factorisation and solve
  double evaluate_s = 0.0;   // back-substitution of the points fused with the candidate's cost
};

struct SolverSummary {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;             // trial steps
  int successful_iterations = 0;  // accepted steps
  Termination termination = Termination::kMaxIterations;
  std::string message;
  LinearSolverType linear_solver_used = LinearSolverType::kDense;
  bool fixed_block_sizes = true;  // the compiled <2,3,C> eliminator ran (false: dynamic fallback)
  Isa isa = Isa::kScalar;         // of the Schur elimination kernels
  int num_active_observations = 0;
  int reduced_dimension = 0;  // rows of the reduced camera system
  int num_free_points = 0;
  SolverTimings timings;
  std::vector<IterationLog> iterations_log;

  bool converged() const { return IsConverged(termination); }
};

}  // namespace attslam::kernels::ba
