// CHOLMOD (SuiteSparse) sparse Cholesky of a symmetric positive definite matrix whose pattern is fixed: the
// fill-reducing ordering and symbolic factorisation are computed once (Analyze) and reused by every numeric
// factorisation of new values (Factorize), as the LM iterations of one solve all share the pattern of S.
// cholmod.h stays in the .cc file.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "kernels/common/status.h"

namespace attslam::kernels::ba::internal {

class CholmodFactor {
 public:
  CholmodFactor();
  ~CholmodFactor();
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  // The upper triangle of an n x n symmetric matrix in compressed columns (rows ascending in each column).
  Status Analyze(int n, const std::vector<std::int64_t>& col_ptr, const std::vector<std::int64_t>& row_idx);
  // Values in the order of row_idx. kNumerical when the matrix is not positive definite (names the column).
  Status Factorize(const double* values);
  // x = A^-1 b for ncols right-hand sides (column-major n x ncols); needs a successful Factorize.
  Status Solve(const double* b, int ncols, double* x) const;
  // log det A = 2 sum log diag(L) of the last successful factorisation.
  double LogDeterminant() const;
  // True when CHOLMOD chose a supernodal factor.
  bool supernodal() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace attslam::kernels::ba::internal
