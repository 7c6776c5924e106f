// What the Levenberg-Marquardt loop needs from a BA problem, independent of the residual type and block sizes.
// BlockProblem<Model, kC> (block_problem.h) implements it for the compiled-in sizes and the dynamic fallback.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <memory>

#include "kernels/ba/internal/schur_kernel.h"
#include "kernels/ba/problem.h"
#include "kernels/ba/solver_options.h"
#include "kernels/common/status.h"

namespace attslam::kernels::ba::internal {

class ParallelExecutor;
class ReducedSystem;
struct Workspace;

// Huber as iteratively reweighted least squares, on s = w info |r|^2 with threshold delta^2 (g2o / ORB-SLAM):
//   rho(s) = s for s <= delta^2, 2 delta sqrt(s) - delta^2 beyond;  rho'(s) = 1 or delta / sqrt(s).
struct Robust {
  double delta = 0.0;  // <= 0: no kernel
  double Rho(double s) const {
    if (delta <= 0.0 || s <= delta * delta) return s;
    return 2.0 * delta * std::sqrt(s) - delta * delta;
  }
  double Weight(double s) const {
    if (delta <= 0.0 || s <= delta * delta) return 1.0;
    return delta / std::sqrt(s);
  }
  // sqrt(rho'(s)), the factor on the square-root-weighted residual and Jacobians; 1 in the quadratic part.
  double SqrtWeight(double s) const {
    if (delta <= 0.0 || s <= delta * delta) return 1.0;
    return std::sqrt(delta / std::sqrt(s));
  }
};

struct CandidateEvaluation {
  double cost = 0.0;            // +inf when not finite
  double model_decrease = 0.0;  // L(0) - L(delta) = -delta' g - 0.5 delta' H delta of the IRLS quadratic model
};

class LinearizedProblem {
 public:
  virtual ~LinearizedProblem() = default;

  // Cost at the current estimate, +inf when not finite.
  virtual double Cost() = 0;
  // The first observation (original index) whose residual is not finite at the current estimate, or -1.
  virtual int FirstNonFiniteObservation() const = 0;

  // Residuals, Jacobians and IRLS weights at x, fused with the Schur elimination for the given trust region
  // radius (radius = +inf: no damping). kNumerical when a point block V_j + D_j is not positive definite.
  virtual Status LinearizeAndEliminate(double radius) = 0;
  // Schur elimination only, from the stored Jacobians (a rejected step retried with another radius).
  virtual Status Eliminate(double radius) = 0;
  // Points' steps from the camera step: dp_j = -(V_j + D_j)^-1 (g_j + W_j' dc).
  virtual void BackSubstitute(const Eigen::VectorXd& camera_step) = 0;
  // BackSubstitute fused with forming x + delta and evaluating its cost (one pass over the points), and the model
  // decrease of delta. `linearize_candidate`: the caller will linearise at x + delta if it is accepted; a problem
  // may then linearise the candidate in this pass (it computes the residuals anyway), and LinearizeAndEliminate
  // after AcceptCandidate only eliminates.
  virtual CandidateEvaluation EvaluateStep(const Eigen::VectorXd& camera_step, bool linearize_candidate) = 0;
  virtual void AcceptCandidate() = 0;

  virtual double GradientMaxNorm() const = 0;  // after a linearisation
  virtual double StepNorm() const = 0;         // |delta|
  virtual double ParameterNorm() const = 0;    // |x| (rotation vectors, translations, intrinsics, points)

  virtual void WriteBack(Problem* problem) const = 0;
  // The full step: camera blocks then points (3 per free point, in point order), for tests.
  virtual Eigen::VectorXd FullStep() const = 0;
  virtual bool fixed_block_sizes() const = 0;
};

// The BlockProblem for problem.model: <2,3,6> / <2,3,9> compiled in, or the Eigen::Dynamic fallback. Its
// buffers are the workspace's, whose structure must have been built for `problem`. `marginal_mode` drops points seen by
// fewer than two cameras (they carry no information on the cameras once marginalised, and their undamped V_j is
// singular).
std::unique_ptr<LinearizedProblem> MakeLinearizedProblem(const Problem& problem, Workspace* workspace,
                                                         const SolverOptions& options, const ParallelExecutor& exec,
                                                         ReducedSystem* system, bool marginal_mode,
                                                         const SchurKernels& kernels);

}  // namespace attslam::kernels::ba::internal
