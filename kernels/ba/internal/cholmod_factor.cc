#include "kernels/ba/internal/cholmod_factor.h"

#include <cholmod.h>

#include <cmath>
#include <cstring>
#include <string>

namespace attslam::kernels::ba::internal {

struct CholmodFactor::Impl {
  cholmod_common common{};
  cholmod_sparse* A = nullptr;
  cholmod_factor* L = nullptr;
  int n = 0;
  bool factorized = false;

  Impl() {
    cholmod_l_start(&common);
    common.print = 0;  // failures are reported through Status, not printed
  }
  ~Impl() {
    if (L != nullptr) cholmod_l_free_factor(&L, &common);
    if (A != nullptr) cholmod_l_free_sparse(&A, &common);
    cholmod_l_finish(&common);
  }
};

CholmodFactor::CholmodFactor() : impl_(std::make_unique<Impl>()) {}
CholmodFactor::~CholmodFactor() = default;

Status CholmodFactor::Analyze(int n, const std::vector<std::int64_t>& col_ptr,
                              const std::vector<std::int64_t>& row_idx) {
  Impl& m = *impl_;
  if (m.L != nullptr) cholmod_l_free_factor(&m.L, &m.common);
  if (m.A != nullptr) cholmod_l_free_sparse(&m.A, &m.common);
  m.factorized = false;
  m.n = n;
  const std::size_t nnz = row_idx.size();
  // stype = 1: only the upper triangle is stored and used.
  m.A = cholmod_l_allocate_sparse(n, n, nnz, /*sorted=*/1, /*packed=*/1, /*stype=*/1, CHOLMOD_REAL, &m.common);
  if (m.A == nullptr)
    return Status::Internal("CHOLMOD: cannot allocate a " + std::to_string(n) + "x" + std::to_string(n) +
                            " sparse matrix with " + std::to_string(nnz) + " entries");
  auto* p = static_cast<SuiteSparse_long*>(m.A->p);
  auto* i = static_cast<SuiteSparse_long*>(m.A->i);
  for (int c = 0; c <= n; ++c) p[c] = static_cast<SuiteSparse_long>(col_ptr[c]);
  for (std::size_t k = 0; k < nnz; ++k) i[k] = static_cast<SuiteSparse_long>(row_idx[k]);
  std::memset(m.A->x, 0, nnz * sizeof(double));
  m.L = cholmod_l_analyze(m.A, &m.common);
  if (m.L == nullptr || m.common.status < CHOLMOD_OK) {
    return Status::Internal("CHOLMOD: symbolic analysis failed (status " + std::to_string(m.common.status) + ")");
  }
  return Status::Ok();
}

Status CholmodFactor::Factorize(const double* values) {
  Impl& m = *impl_;
  if (m.L == nullptr) return Status::Internal("CHOLMOD: Factorize before Analyze");
  std::memcpy(m.A->x, values, m.A->nzmax * sizeof(double));
  m.factorized = false;
  const int ok = cholmod_l_factorize(m.A, m.L, &m.common);
  if (!ok || m.common.status < CHOLMOD_OK) {
    return Status::Internal("CHOLMOD: numeric factorisation failed (status " + std::to_string(m.common.status) + ")");
  }
  if (m.common.status == CHOLMOD_NOT_POSDEF || static_cast<long long>(m.L->minor) < m.n) {
    return Status::Numerical("reduced camera system is not positive definite (CHOLMOD: leading minor of order " +
                             std::to_string(static_cast<long long>(m.L->minor) + 1) + " of " + std::to_string(m.n) +
                             ")");
  }
  m.factorized = true;
  return Status::Ok();
}

Status CholmodFactor::Solve(const double* b, int ncols, double* x) const {
  Impl& m = *impl_;
  if (!m.factorized) return Status::Internal("CHOLMOD: Solve without a successful Factorize");
  cholmod_dense* B = cholmod_l_allocate_dense(m.n, ncols, m.n, CHOLMOD_REAL, &m.common);
  if (B == nullptr) return Status::Internal("CHOLMOD: cannot allocate the right-hand side");
  std::memcpy(B->x, b, sizeof(double) * static_cast<std::size_t>(m.n) * ncols);
  cholmod_dense* X = cholmod_l_solve(CHOLMOD_A, m.L, B, &m.common);
  cholmod_l_free_dense(&B, &m.common);
  if (X == nullptr) return Status::Internal("CHOLMOD: solve failed (status " + std::to_string(m.common.status) + ")");
  std::memcpy(x, X->x, sizeof(double) * static_cast<std::size_t>(m.n) * ncols);
  cholmod_l_free_dense(&X, &m.common);
  return Status::Ok();
}

double CholmodFactor::LogDeterminant() const {
  const Impl& m = *impl_;
  if (!m.factorized) return std::nan("");
  const cholmod_factor* L = m.L;
  const auto* Lx = static_cast<const double*>(L->x);
  double log_det = 0.0;
  if (L->is_super) {
    // Supernode s spans columns super[s] .. super[s+1]-1, stored column-major with nsrow rows from px[s].
    const auto* super = static_cast<const SuiteSparse_long*>(L->super);
    const auto* pi = static_cast<const SuiteSparse_long*>(L->pi);
    const auto* px = static_cast<const SuiteSparse_long*>(L->px);
    for (std::size_t s = 0; s < L->nsuper; ++s) {
      const SuiteSparse_long ncols = super[s + 1] - super[s];
      const SuiteSparse_long nsrow = pi[s + 1] - pi[s];
      for (SuiteSparse_long j = 0; j < ncols; ++j) log_det += 2.0 * std::log(Lx[px[s] + j * nsrow + j]);
    }
    return log_det;
  }
  // Simplicial: the diagonal entry is first in each column; it is L_jj (LL') or D_jj (LDL').
  const auto* Lp = static_cast<const SuiteSparse_long*>(L->p);
  for (int j = 0; j < m.n; ++j) {
    const double d = Lx[Lp[j]];
    log_det += L->is_ll ? 2.0 * std::log(d) : std::log(d);
  }
  return log_det;
}

bool CholmodFactor::supernodal() const {
  return impl_->L != nullptr && impl_->L->is_super;
}

}  // namespace attslam::kernels::ba::internal
