// The Levenberg-Marquardt trust-region loop (strategy and tolerances: kernels/ba/solver_options.h), written once
// against LinearizedProblem and ReducedSystem so that every residual type and block size shares it.
#pragma once

#include "kernels/ba/internal/linearized_problem.h"
#include "kernels/ba/internal/reduced_system.h"
#include "kernels/ba/solver_options.h"

namespace attslam::kernels::ba::internal {

// Runs from the problem's current estimate, whose (finite) cost is initial_cost, and leaves the best iterate in
// `problem`. Fills everything in `summary` except the setup fields and timings.total_s / setup_s.
void RunLevenbergMarquardt(const SolverOptions& options, double initial_cost, LinearizedProblem* problem,
                           ReducedSystem* system, SolverSummary* summary);

}  // namespace attslam::kernels::ba::internal
