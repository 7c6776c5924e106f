// `attslam ba`: solve a Bundle Adjustment in the Large problem with kernels/ba (Schur-complement LM) and print the
// initial and final cost, iterations, time and why it stopped. --json for scripts, --log for every iteration,
// --output to write the optimised problem back in BAL format.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "kernels/ba/bal_reader.h"
#include "kernels/ba/bundle_adjuster.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"

namespace attslam::cli {
namespace {

namespace ba = attslam::kernels::ba;

struct BaRequest {
  std::string path;
  std::string output;
  ba::SolverOptions options;
  bool json = false;
  bool log = false;
};

// The command line as given; ParseRequest checks it and turns it into a BaRequest.
struct BaArgs {
  std::string path;
  long long threads = 1;
  long long max_iterations = 50;
  double huber = 0.0;
  std::string linear = "auto";
  std::string output;
  bool log = false;
  bool json = false;
};

void AddOptions(CLI::App& app, BaArgs& a) {
  app.add_option("PROBLEM", a.path, "BAL problem file (problem-*.txt)")->type_name("")->required();
  app.add_option("--threads", a.threads, "worker threads")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_option("--max-iterations", a.max_iterations, "maximum LM iterations (trial steps)")
      ->type_name("K")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_option("--huber", a.huber, "Huber threshold on the residual norm; 0: no robust kernel")
      ->type_name("DELTA")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--linear", a.linear, "reduced camera system solver: auto, dense or cholmod")
      ->type_name("TYPE")
      ->capture_default_str();
  app.add_option("--output", a.output, "write the optimised problem in BAL format")->type_name("FILE");
  app.add_flag("--log", a.log, "print every iteration");
  app.add_flag("--json", a.json, "print JSON");
}

Result<BaRequest> ParseRequest(const BaArgs& a) {
  BaRequest r;
  r.path = a.path;
  r.options.huber_delta = a.huber;
  if (a.threads < 1 || a.threads > 256)
    return Status::InvalidArgument("--threads: expected 1 .. 256, got " + std::to_string(a.threads));
  if (a.max_iterations < 0 || a.max_iterations > 1'000'000) {
    return Status::InvalidArgument("--max-iterations: expected 0 .. 1000000, got " + std::to_string(a.max_iterations));
  }
  if (r.options.huber_delta < 0.0) return Status::InvalidArgument("--huber: expected a threshold >= 0 (0: none)");
  r.options.num_threads = static_cast<int>(a.threads);
  r.options.max_iterations = static_cast<int>(a.max_iterations);
  Result<ba::LinearSolverType> linear = ba::ParseLinearSolverType(a.linear);
  if (!linear.ok()) return Status::InvalidArgument("--linear: expected auto, dense or cholmod, got '" + a.linear + "'");
  r.options.linear_solver = *linear;
  r.json = a.json;
  r.log = a.log;
  r.options.log_iterations = r.log;
  r.output = a.output;
  ATTSLAM_RETURN_IF_ERROR(r.options.Validate());
  return r;
}

nlohmann::json ToJson(const BaRequest& r, const ba::Problem& p, const ba::SolverSummary& s) {
  nlohmann::json j;
  j["problem"] = r.path;
  j["cameras"] = p.cameras.size();
  j["points"] = p.points.size();
  j["observations"] = p.observations.size();
  j["threads"] = r.options.num_threads;
  j["initial_cost"] = s.initial_cost;
  j["final_cost"] = s.final_cost;
  j["iterations"] = s.iterations;
  j["successful_iterations"] = s.successful_iterations;
  j["termination"] = std::string(ba::TerminationName(s.termination));
  j["converged"] = s.converged();
  j["message"] = s.message;
  j["linear_solver"] = std::string(ba::LinearSolverTypeName(s.linear_solver_used));
  j["reduced_dimension"] = s.reduced_dimension;
  j["fixed_block_sizes"] = s.fixed_block_sizes;
  j["time_s"] = {{"total", s.timings.total_s},
                 {"setup", s.timings.setup_s},
                 {"linearize", s.timings.linearize_s},
                 {"solve", s.timings.solve_s},
                 {"evaluate", s.timings.evaluate_s}};
  if (r.log) {
    nlohmann::json its = nlohmann::json::array();
    for (const ba::IterationLog& it : s.iterations_log) {
      its.push_back({{"iteration", it.iteration},
                     {"cost", it.cost},
                     {"cost_change", it.cost_change},
                     {"gradient_max_norm", it.gradient_max_norm},
                     {"step_norm", it.step_norm},
                     {"relative_decrease", it.relative_decrease},
                     {"trust_region_radius", it.trust_region_radius},
                     {"accepted", it.step_accepted},
                     {"time_s", it.time_s}});
    }
    j["iterations_log"] = its;
  }
  return j;
}

void PrintHuman(const BaRequest& r, const ba::Problem& p, const ba::SolverSummary& s) {
  if (r.log) {
    std::printf("%4s  %-14s %-11s %-11s %-11s %-9s %-10s %s\n", "iter", "cost", "change", "|gradient|", "|step|", "rho",
                "radius", "time");
    for (const ba::IterationLog& it : s.iterations_log) {
      std::printf("%4d  %.8e %+.3e %.3e  %.3e  %+.2e %.3e  %.4f s%s\n", it.iteration, it.cost, it.cost_change,
                  it.gradient_max_norm, it.step_norm, it.relative_decrease, it.trust_region_radius, it.time_s,
                  it.step_accepted ? "" : "  (rejected)");
    }
  }
  std::printf("problem        %s: %zu cameras, %zu points, %zu observations\n", r.path.c_str(), p.cameras.size(),
              p.points.size(), p.observations.size());
  std::printf("initial cost   %.6e\n", s.initial_cost);
  std::printf("final cost     %.6e\n", s.final_cost);
  std::printf("iterations     %d (%d accepted)\n", s.iterations, s.successful_iterations);
  std::printf(
      "time           %.3f s (setup %.3f, linearize + Schur %.3f, solve %.3f, back-substitute + evaluate "
      "%.3f), %d thread%s\n",
      s.timings.total_s, s.timings.setup_s, s.timings.linearize_s, s.timings.solve_s, s.timings.evaluate_s,
      r.options.num_threads, r.options.num_threads == 1 ? "" : "s");
  std::printf("linear solver  %s, reduced system %d x %d, %s block sizes\n",
              std::string(ba::LinearSolverTypeName(s.linear_solver_used)).c_str(), s.reduced_dimension,
              s.reduced_dimension, s.fixed_block_sizes ? "compiled" : "dynamic");
  std::printf("termination    %s: %s\n", std::string(ba::TerminationName(s.termination)).c_str(), s.message.c_str());
}

}  // namespace

CommandText BaCommandText() {
  CommandText t;
  t.name = "ba";
  t.summary = "solve a BAL bundle-adjustment problem (Schur-complement Levenberg-Marquardt)";
  t.usage =
      "attslam ba PROBLEM.txt [--threads N] [--max-iterations K] [--huber DELTA] [--linear auto|dense|cholmod] "
      "[--json]";
  t.description =
      "Reads a Bundle Adjustment in the Large problem (angle-axis, translation, f, k1, k2 per camera; the camera "
      "looks down -z) and minimises 0.5 sum |r|^2 over all cameras and points with Levenberg-Marquardt, the points "
      "eliminated by the Schur complement. Tolerances are Ceres's defaults (function 1e-6, gradient 1e-10, "
      "parameter 1e-8). Exit code 1 when the solve ends in a numerical failure.";
  return t;
}

int RunBa(const std::vector<std::string>& argv) {
  const CommandText text = BaCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  BaArgs args;
  AddOptions(app, args);
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;
  Result<BaRequest> request = ParseRequest(args);
  if (!request.ok()) {
    PrintError("ba", request.status());
    return kExitUsage;
  }
  Result<ba::Problem> problem = ba::ReadBalProblem(request->path);
  if (!problem.ok()) {
    PrintError("ba", problem.status());
    return kExitFailure;
  }
  Result<ba::SolverSummary> summary = ba::Solve(request->options, &*problem);
  if (!summary.ok()) {
    PrintError("ba", summary.status().WithContext(request->path));
    return kExitFailure;
  }
  if (request->json) {
    std::printf("%s\n", ToJson(*request, *problem, *summary).dump(2).c_str());
  } else {
    PrintHuman(*request, *problem, *summary);
  }
  if (!request->output.empty()) {
    if (Status st = ba::WriteBalProblem(request->output, *problem); !st.ok()) {
      PrintError("ba", st);
      return kExitFailure;
    }
  }
  return summary->termination == ba::Termination::kNumericalFailure ? kExitFailure : kExitOk;
}

}  // namespace attslam::cli
