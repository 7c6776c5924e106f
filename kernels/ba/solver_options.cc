#include "kernels/ba/solver_options.h"

#include <cmath>
#include <string>

#include "kernels/common/format.h"

namespace attslam::kernels::ba {

namespace {

Status Bad(const char* field, const std::string& expected, const std::string& got) {
  return Status::InvalidArgument(std::string("SolverOptions.") + field + ": expected " + expected + ", got " + got);
}

}  // namespace

std::string_view LinearSolverTypeName(LinearSolverType type) {
  switch (type) {
    case LinearSolverType::kAuto:
      return "auto";
    case LinearSolverType::kDense:
      return "dense";
    case LinearSolverType::kCholmod:
      return "cholmod";
  }
  return "unknown";
}

Result<LinearSolverType> ParseLinearSolverType(std::string_view name) {
  if (name == "auto") return LinearSolverType::kAuto;
  if (name == "dense") return LinearSolverType::kDense;
  if (name == "cholmod") return LinearSolverType::kCholmod;
  return Status::InvalidArgument("linear solver: expected auto, dense or cholmod, got '" + std::string(name) + "'");
}

std::string_view TerminationName(Termination t) {
  switch (t) {
    case Termination::kFunctionTolerance:
      return "function_tolerance";
    case Termination::kGradientTolerance:
      return "gradient_tolerance";
    case Termination::kParameterTolerance:
      return "parameter_tolerance";
    case Termination::kMinTrustRegionRadius:
      return "min_trust_region_radius";
    case Termination::kMaxIterations:
      return "max_iterations";
    case Termination::kNumericalFailure:
      return "numerical_failure";
  }
  return "unknown";
}

Status SolverOptions::Validate() const {
  if (max_iterations < 0) return Bad("max_iterations", ">= 0", std::to_string(max_iterations));
  const std::pair<const char*, double> non_negative[] = {{"function_tolerance", function_tolerance},
                                                         {"gradient_tolerance", gradient_tolerance},
                                                         {"parameter_tolerance", parameter_tolerance},
                                                         {"min_relative_decrease", min_relative_decrease},
                                                         {"min_lm_diagonal", min_lm_diagonal}};
  for (const auto& [name, v] : non_negative) {
    if (!(v >= 0.0) || !std::isfinite(v)) return Bad(name, "a finite value >= 0", MessageNumber(v));
  }
  if (!(initial_trust_region_radius > 0.0) || !std::isfinite(initial_trust_region_radius)) {
    return Bad("initial_trust_region_radius", "a finite value > 0", MessageNumber(initial_trust_region_radius));
  }
  if (!(max_trust_region_radius >= initial_trust_region_radius)) {
    return Bad("max_trust_region_radius", ">= initial_trust_region_radius", MessageNumber(max_trust_region_radius));
  }
  if (!(min_trust_region_radius >= 0.0) || min_trust_region_radius > initial_trust_region_radius) {
    return Bad("min_trust_region_radius", "in [0, initial_trust_region_radius]",
               MessageNumber(min_trust_region_radius));
  }
  if (!(max_lm_diagonal >= min_lm_diagonal))
    return Bad("max_lm_diagonal", ">= min_lm_diagonal", MessageNumber(max_lm_diagonal));
  if (max_consecutive_invalid_steps < 0) {
    return Bad("max_consecutive_invalid_steps", ">= 0", std::to_string(max_consecutive_invalid_steps));
  }
  if (!std::isfinite(huber_delta))
    return Bad("huber_delta", "a finite value (<= 0: no robust kernel)", MessageNumber(huber_delta));
  if (dense_max_dimension < 0) return Bad("dense_max_dimension", ">= 0", std::to_string(dense_max_dimension));
  if (num_threads < 1 || num_threads > 256) return Bad("num_threads", "1 .. 256", std::to_string(num_threads));
  if (isa && !IsaSupported(*isa)) return Bad("isa", "an instruction set this CPU runs", std::string(IsaName(*isa)));
  return Status::Ok();
}

}  // namespace attslam::kernels::ba
