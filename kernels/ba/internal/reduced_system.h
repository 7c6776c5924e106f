// The reduced camera system  S delta_c = b  of one Schur elimination, and its factorisation.
//
//   S = U + D_c - sum_j W_j (V_j + D_j)^-1 W_j'       b = -g_c + sum_j W_j (V_j + D_j)^-1 g_j
// with U = J_c' J_c, W_j = J_c' J_j, V_j = J_j' J_j (weighted), g the gradient and D the LM damping. Each worker
// thread accumulates its points into its own Slot (no atomics, no locks); Combine() adds the slots, then the
// damping diag(U) / radius goes onto the diagonal. The values are factorised densely (Eigen LLT, in place) or with
// CHOLMOD, whose symbolic analysis is computed by Setup() once and reused by every Factorize().
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "kernels/ba/internal/cholmod_factor.h"
#include "kernels/ba/internal/structure.h"
#include "kernels/common/status.h"

namespace attslam::kernels::ba::internal {

class ParallelExecutor;

class ReducedSystem {
 public:
  struct Slot {
    std::vector<double> values;  // S (upper blocks) in the layout of Structure
    Eigen::VectorXd wq;          // sum_j W_j V_j^-1 g_j
    Eigen::VectorXd gc;          // camera gradient J_c' r
    Eigen::VectorXd u_diag;      // diag(U)
  };

  // The slots are storage owned by the caller (a Workspace reused across solves); they are resized here.
  ReducedSystem(const Structure& s, int num_slots, bool use_cholmod, std::vector<Slot>* slots);
  ~ReducedSystem();

  // CHOLMOD: build the scalar upper pattern of S and analyse it once.
  Status Setup();

  Slot& slot(int i) { return slots_[i]; }
  void ZeroSlots();
  // Sums the slots into slot 0 and forms b; then S += diag(clamp(diag(U), lo, hi)) / radius.
  void Combine(const ParallelExecutor& exec, double radius, double min_diagonal, double max_diagonal);

  // Factorises S. kNumerical when not positive definite or not finite: a state the solver handles.
  Status Factorize();
  // x = S^-1 rhs (N x k) with the last factorisation.
  Status Solve(const Eigen::MatrixXd& rhs, Eigen::MatrixXd* x) const;
  double LogDeterminant() const;

  const Eigen::VectorXd& b() const { return b_; }
  const Eigen::VectorXd& gc() const { return slots_[0].gc; }
  const Eigen::VectorXd& damping() const { return damping_; }  // the D_c / radius added to S
  bool uses_cholmod() const { return use_cholmod_; }
  int dim() const { return s_.dim; }

 private:
  const Structure& s_;
  bool use_cholmod_;
  std::vector<Slot>& slots_;
  Eigen::VectorXd b_;
  Eigen::VectorXd damping_;
  // Dense path: the factor lives in slot 0's values (in-place LLT of the upper triangle).
  std::unique_ptr<Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Upper>> dense_llt_;
  bool dense_factorized_ = false;
  // CHOLMOD path.
  std::unique_ptr<CholmodFactor> cholmod_;
  std::vector<std::int64_t> csc_col_ptr_, csc_row_idx_, csc_source_;  // csc value k = values[csc_source_[k]]
  std::vector<double> csc_values_;
};

}  // namespace attslam::kernels::ba::internal
