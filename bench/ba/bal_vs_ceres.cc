// bal_vs_ceres PROBLEM.txt [--threads N] [--repeats R] [--max-iterations K] [--linear auto|dense|cholmod] [--json]
//
// Solves a BAL problem with kernels/ba and with Ceres (SPARSE_SCHUR, automatic differentiation of Ceres's
// SnavelyReprojectionError) in the same process, alternating the two R times so that both see the same machine
// load, with the same threads and tolerances and no rescaling of the data. Prints both costs, iterations,
// the median wall times and their ratio (ours / Ceres). The timed span is the solve: kernels::ba::Solve (with its
// setup) and ceres::Solve (with its preprocessing); building the Ceres problem is not timed.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench/ba/ceres_reference.h"
#include "kernels/ba/bal_reader.h"
#include "kernels/ba/bundle_adjuster.h"

namespace {

using namespace attslam;
using namespace attslam::kernels::ba;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int Usage() {
  std::fprintf(stderr,
               "usage: bal_vs_ceres PROBLEM.txt [--threads N] [--repeats R] [--max-iterations K] "
               "[--linear auto|dense|cholmod] [--json]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  SolverOptions options;
  options.num_threads = 2;
  int repeats = 3;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (a == "--threads" || a == "--repeats" || a == "--max-iterations" || a == "--linear") {
      const char* v = value();
      if (v == nullptr) return Usage();
      if (a == "--threads") options.num_threads = std::atoi(v);
      if (a == "--repeats") repeats = std::max(1, std::atoi(v));
      if (a == "--max-iterations") options.max_iterations = std::atoi(v);
      if (a == "--linear") {
        Result<LinearSolverType> t = ParseLinearSolverType(v);
        if (!t.ok()) {
          std::fprintf(stderr, "bal_vs_ceres: %s\n", t.status().ToString().c_str());
          return 2;
        }
        options.linear_solver = *t;
      }
    } else if (a == "--json") {
      json = true;
    } else if (!a.empty() && a[0] != '-' && path.empty()) {
      path = a;
    } else {
      return Usage();
    }
  }
  if (path.empty()) return Usage();
  if (Status st = options.Validate(); !st.ok()) {
    std::fprintf(stderr, "bal_vs_ceres: %s\n", st.ToString().c_str());
    return 2;
  }
  Result<Problem> problem = ReadBalProblem(path);
  if (!problem.ok()) {
    std::fprintf(stderr, "bal_vs_ceres: %s\n", problem.status().ToString().c_str());
    return 1;
  }
  const ceres::Solver::Options ceres_options = bench::MakeCeresOptions(options, ceres::SPARSE_SCHUR);

  std::vector<double> ours_s, ceres_s;
  SolverSummary ours;
  bench::CeresRun theirs;
  for (int r = 0; r < repeats; ++r) {
    Problem a = *problem;
    const auto t0 = std::chrono::steady_clock::now();
    Result<SolverSummary> s = Solve(options, &a);
    ours_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (!s.ok()) {
      std::fprintf(stderr, "bal_vs_ceres: %s\n", s.status().ToString().c_str());
      return 1;
    }
    ours = *s;
    Problem b = *problem;
    theirs = bench::SolveWithCeres(ceres_options, 0.0, &b);
    ceres_s.push_back(theirs.solve_s);
  }
  const double ours_med = Median(ours_s), ceres_med = Median(ceres_s);
  if (json) {
    std::printf("{\"problem\": \"%s\", \"threads\": %d, \"repeats\": %d,\n", path.c_str(), options.num_threads,
                repeats);
    std::printf(
        " \"ours\": {\"initial_cost\": %.9e, \"final_cost\": %.9e, \"iterations\": %d, \"median_s\": %.6f, "
        "\"linear_solver\": \"%s\", \"termination\": \"%s\"},\n",
        ours.initial_cost, ours.final_cost, ours.iterations, ours_med,
        std::string(LinearSolverTypeName(ours.linear_solver_used)).c_str(),
        std::string(TerminationName(ours.termination)).c_str());
    std::printf(" \"ceres\": {\"initial_cost\": %.9e, \"final_cost\": %.9e, \"iterations\": %d, \"median_s\": %.6f},\n",
                theirs.initial_cost, theirs.final_cost, theirs.iterations, ceres_med);
    std::printf(" \"time_ratio\": %.4f}\n", ours_med / ceres_med);
    return 0;
  }
  std::printf("problem      %s (%zu cameras, %zu points, %zu observations), %d threads, %d repeats\n", path.c_str(),
              problem->cameras.size(), problem->points.size(), problem->observations.size(), options.num_threads,
              repeats);
  std::printf("attslam      cost %.6e -> %.6e  %2d iterations  median %.3f s  (%s, %s)\n", ours.initial_cost,
              ours.final_cost, ours.iterations, ours_med,
              std::string(LinearSolverTypeName(ours.linear_solver_used)).c_str(), ours.message.c_str());
  std::printf("ceres        cost %.6e -> %.6e  %2d iterations  median %.3f s  (SPARSE_SCHUR, %s)\n",
              theirs.initial_cost, theirs.final_cost, theirs.iterations, ceres_med, theirs.termination.c_str());
  std::printf("time ratio   %.3f (attslam / ceres)\n", ours_med / ceres_med);
  std::printf(
      "attslam timings of the last run: setup %.3f  linearize+schur %.3f  solve %.3f  back-sub+evaluate "
      "%.3f  total %.3f s\n",
      ours.timings.setup_s, ours.timings.linearize_s, ours.timings.solve_s, ours.timings.evaluate_s,
      ours.timings.total_s);
  return 0;
}
