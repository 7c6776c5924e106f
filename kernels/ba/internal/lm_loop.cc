#include "kernels/ba/internal/lm_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace attslam::kernels::ba::internal {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string Sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6e", v);
  return buf;
}

}  // namespace

void RunLevenbergMarquardt(const SolverOptions& o, double initial_cost, LinearizedProblem* lp, ReducedSystem* rs,
                           SolverSummary* sum) {
  SolverTimings& t = sum->timings;
  auto tic = Clock::now();
  double x_cost = initial_cost;
  sum->initial_cost = sum->final_cost = x_cost;

  double radius = o.initial_trust_region_radius;
  double decrease_factor = 2.0;  // Nielsen's nu
  bool linearize = true;
  int invalid_steps = 0;
  double x_norm = lp->ParameterNorm();
  double gradient_max_norm = 0.0;
  Eigen::MatrixXd dc;

  for (;;) {
    const auto iter_start = Clock::now();
    if (sum->iterations >= o.max_iterations) {  // checked first: no linearisation that no step would use
      sum->termination = Termination::kMaxIterations;
      sum->message = "maximum number of iterations reached (" + std::to_string(o.max_iterations) + ")";
      break;
    }
    // 1. Linearise (after an accepted step) and eliminate the points with the damping of this radius.
    tic = Clock::now();
    Status st = linearize ? lp->LinearizeAndEliminate(radius) : lp->Eliminate(radius);
    t.linearize_s += Seconds(tic, Clock::now());
    if (linearize) {
      gradient_max_norm = lp->GradientMaxNorm();
      linearize = false;
      if (gradient_max_norm <= o.gradient_tolerance) {
        sum->termination = Termination::kGradientTolerance;
        sum->message =
            "gradient tolerance reached: max |g| " + Sci(gradient_max_norm) + " <= " + Sci(o.gradient_tolerance);
        break;
      }
    }
    ++sum->iterations;
    IterationLog log;
    log.iteration = sum->iterations;
    log.trust_region_radius = radius;
    log.gradient_max_norm = gradient_max_norm;
    log.cost = x_cost;

    // 2. Solve the reduced camera system.
    if (st.ok()) {
      tic = Clock::now();
      st = rs->Factorize();
      if (st.ok()) st = rs->Solve(rs->b(), &dc);
      if (st.ok() && !dc.allFinite()) st = Status::Numerical("the camera step is not finite");
      t.solve_s += Seconds(tic, Clock::now());
    }
    if (!st.ok()) {
      // An invalid step: shrink the trust region as for a rejected one (Ceres), give up after too many in a row.
      ++invalid_steps;
      if (o.log_iterations) sum->iterations_log.push_back(log);
      if (invalid_steps > o.max_consecutive_invalid_steps) {
        sum->termination = Termination::kNumericalFailure;
        sum->message =
            "numerical failure: " + std::to_string(invalid_steps) + " consecutive invalid steps; last: " + st.message();
        break;
      }
      radius /= decrease_factor;
      decrease_factor *= 2.0;
      if (radius < o.min_trust_region_radius) {
        sum->termination = Termination::kNumericalFailure;
        sum->message = "numerical failure: trust region radius below " + Sci(o.min_trust_region_radius) +
                       " after invalid steps; last: " + st.message();
        break;
      }
      continue;
    }
    invalid_steps = 0;

    // 3. Back-substitute the points and evaluate the candidate, in one pass.
    tic = Clock::now();
    // The candidate is worth linearising when another iteration may follow (a step taken in the last one is not
    // linearised again).
    const CandidateEvaluation cand = lp->EvaluateStep(dc.col(0), sum->iterations < o.max_iterations);
    t.evaluate_s += Seconds(tic, Clock::now());
    const double step_norm = lp->StepNorm();
    const double cost_change = x_cost - cand.cost;
    log.step_norm = step_norm;
    log.cost_change = cost_change;
    log.relative_decrease = cand.model_decrease > 0.0 ? cost_change / cand.model_decrease : 0.0;

    // 4. Convergence on the trial (Ceres: x stays, the candidate is not taken).
    if (step_norm <= o.parameter_tolerance * (x_norm + o.parameter_tolerance)) {
      sum->termination = Termination::kParameterTolerance;
      sum->message = "parameter tolerance reached: |delta| " + Sci(step_norm) + " <= " + Sci(o.parameter_tolerance) +
                     " * (|x| + tol), |x| = " + Sci(x_norm);
      log.time_s = Seconds(iter_start, Clock::now());
      if (o.log_iterations) sum->iterations_log.push_back(log);
      break;
    }
    if (std::isfinite(cand.cost) && std::abs(cost_change) <= o.function_tolerance * x_cost) {
      sum->termination = Termination::kFunctionTolerance;
      sum->message = "function tolerance reached: |cost change| / cost " + Sci(std::abs(cost_change) / x_cost) +
                     " <= " + Sci(o.function_tolerance);
      log.time_s = Seconds(iter_start, Clock::now());
      if (o.log_iterations) sum->iterations_log.push_back(log);
      break;
    }

    // 5. Accept or reject; Nielsen's update of the radius.
    const bool accepted =
        std::isfinite(cand.cost) && cand.model_decrease > 0.0 && log.relative_decrease > o.min_relative_decrease;
    if (accepted) {
      lp->AcceptCandidate();
      x_cost = cand.cost;
      x_norm = lp->ParameterNorm();
      ++sum->successful_iterations;
      const double q = 2.0 * log.relative_decrease - 1.0;
      radius = std::min(o.max_trust_region_radius, radius / std::max(1.0 / 3.0, 1.0 - q * q * q));
      decrease_factor = 2.0;
      linearize = true;
    } else {
      radius /= decrease_factor;
      decrease_factor *= 2.0;
    }
    log.step_accepted = accepted;
    log.cost = x_cost;
    log.time_s = Seconds(iter_start, Clock::now());
    if (o.log_iterations) sum->iterations_log.push_back(log);
    if (!accepted && radius < o.min_trust_region_radius) {
      sum->termination = Termination::kMinTrustRegionRadius;
      sum->message = "minimum trust region radius reached: no step decreases the cost";
      break;
    }
  }
  sum->final_cost = x_cost;
}

}  // namespace attslam::kernels::ba::internal
