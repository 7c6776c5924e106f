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
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/ba/ceres_reference.h"
#include "bench/bench_cli.h"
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

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  SolverOptions options;
  options.num_threads = 2;
  int repeats = 3;
  std::string linear = "auto";
  bool json = false;
  CLI::App app("Solves a BAL problem with kernels/ba and with Ceres (SPARSE_SCHUR) in one process.", "bal_vs_ceres");
  app.add_option("PROBLEM", path, "BAL problem file (problem-*.txt)")->required();
  app.add_option("--threads", options.num_threads, "threads of both solvers")->capture_default_str();
  app.add_option("--repeats", repeats, "solves of each, alternating; the median time counts")->capture_default_str();
  app.add_option("--max-iterations", options.max_iterations, "LM iterations of both")->capture_default_str();
  app.add_option("--linear", linear, "reduced camera system solver of ours: auto, dense or cholmod")
      ->capture_default_str();
  app.add_flag("--json", json, "print JSON");
  if (const std::optional<int> exit_code = bench::ParseCommandLine(app, argc, argv)) return *exit_code;
  repeats = std::max(1, repeats);
  Result<LinearSolverType> linear_type = ParseLinearSolverType(linear);
  if (!linear_type.ok()) {
    std::fprintf(stderr, "bal_vs_ceres: %s\n", linear_type.status().ToString().c_str());
    return 2;
  }
  options.linear_solver = *linear_type;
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
    const nlohmann::json j = {{"problem", path},
                              {"threads", options.num_threads},
                              {"repeats", repeats},
                              {"ours",
                               {{"initial_cost", ours.initial_cost},
                                {"final_cost", ours.final_cost},
                                {"iterations", ours.iterations},
                                {"median_s", ours_med},
                                {"linear_solver", LinearSolverTypeName(ours.linear_solver_used)},
                                {"termination", TerminationName(ours.termination)}}},
                              {"ceres",
                               {{"initial_cost", theirs.initial_cost},
                                {"final_cost", theirs.final_cost},
                                {"iterations", theirs.iterations},
                                {"median_s", ceres_med}}},
                              {"time_ratio", ours_med / ceres_med}};
    std::printf("%s\n", j.dump(1).c_str());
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
