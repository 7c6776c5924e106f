// The Ceres Solver side of the BA benchmarks: the same problems as kernels/ba solves, set up the way a Ceres user
// would (automatic differentiation, angle-axis cameras), with the same tolerances and no rescaling of the data.
#pragma once

#include <ceres/ceres.h>

#include "kernels/ba/bundle_adjuster.h"
#include "kernels/ba/problem.h"
#include "kernels/ba/solver_options.h"

namespace attslam::bench {

struct CeresRun {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;    // trial steps (Ceres's minimizer iterations minus iteration 0)
  double solve_s = 0.0;  // wall time of ceres::Solve
  std::string termination;
};

// Ceres options with our tolerances: trust region LM, Jacobi scaling (Ceres's default), `type`, `threads`.
ceres::Solver::Options MakeCeresOptions(const kernels::ba::SolverOptions& ours, ceres::LinearSolverType type);

// Solves `problem` with Ceres (SnavelyReprojectionError for kBal, an angle-axis pinhole error scaled by
// sqrt(w info) for kPinhole, Huber when huber_delta > 0) and writes the result back into `problem`.
CeresRun SolveWithCeres(const ceres::Solver::Options& options, double huber_delta, kernels::ba::Problem* problem);

// ORB-SLAM's local BA schedule with Ceres, as kernels::ba::RunLocalBundleAdjustment runs it: `first` iterations
// with the Huber kernel, outliers classified on the unweighted chi^2, `second` iterations without the kernel,
// outliers classified again. Returns the summed ceres::Solve time (problem construction not included).
double CeresLocalBundleAdjustment(const kernels::ba::LocalBaOptions& options, ceres::LinearSolverType type,
                                  kernels::ba::Problem* problem);

}  // namespace attslam::bench
