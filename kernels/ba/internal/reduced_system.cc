#include "kernels/ba/internal/reduced_system.h"

#include <algorithm>
#include <string>

#include "kernels/ba/internal/parallel.h"

namespace attslam::kernels::ba::internal {
namespace {

using DenseLlt = Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Upper>;

}  // namespace

ReducedSystem::ReducedSystem(const Structure& s, int num_slots, bool use_cholmod, std::vector<Slot>* slots)
    : s_(s), use_cholmod_(use_cholmod), slots_(*slots) {
  slots_.resize(num_slots);
  for (Slot& sl : slots_) {
    sl.values.resize(std::max<std::int64_t>(s.values_size, 1));
    sl.wq = Eigen::VectorXd::Zero(s.dim);
    sl.gc = Eigen::VectorXd::Zero(s.dim);
    sl.u_diag = Eigen::VectorXd::Zero(s.dim);
  }
  b_ = Eigen::VectorXd::Zero(s.dim);
  damping_ = Eigen::VectorXd::Zero(s.dim);
}

ReducedSystem::~ReducedSystem() = default;

Status ReducedSystem::Setup() {
  if (!use_cholmod_) return Status::Ok();
  ATTSLAM_CHECK(!s_.dense);
  // Scalar upper-triangular CSC of S: column j = b C + jj holds, for each row block a <= b of block column b,
  // the rows a C .. a C + C - 1 (only up to the diagonal when a == b). Blocks are column-major C x C.
  const int C = s_.cam_dim;
  const int nb = static_cast<int>(s_.block_camera.size());
  csc_col_ptr_.assign(s_.dim + 1, 0);
  csc_row_idx_.clear();
  csc_source_.clear();
  for (int b = 0; b < nb; ++b) {
    for (int jj = 0; jj < C; ++jj) {
      const int col = b * C + jj;
      for (int k = s_.col_begin[b]; k < s_.col_begin[b + 1]; ++k) {
        const int a = s_.col_rows[k];
        const int rows = a == b ? jj + 1 : C;
        for (int ii = 0; ii < rows; ++ii) {
          csc_row_idx_.push_back(static_cast<std::int64_t>(a) * C + ii);
          csc_source_.push_back(s_.col_offset[k] + static_cast<std::int64_t>(jj) * C + ii);
        }
      }
      csc_col_ptr_[col + 1] = static_cast<std::int64_t>(csc_row_idx_.size());
    }
  }
  csc_values_.assign(csc_row_idx_.size(), 0.0);
  cholmod_ = std::make_unique<CholmodFactor>();
  return cholmod_->Analyze(s_.dim, csc_col_ptr_, csc_row_idx_);
}

void ReducedSystem::ZeroSlots() {
  for (std::size_t t = 0; t < slots_.size(); ++t) {
    Slot& sl = slots_[t];
    std::fill_n(sl.values.data(), s_.values_size, 0.0);
    sl.wq.setZero();
    sl.gc.setZero();
    sl.u_diag.setZero();
  }
}

void ReducedSystem::Combine(const ParallelExecutor& exec, double radius, double min_diagonal, double max_diagonal) {
  Slot& s0 = slots_[0];
  if (slots_.size() > 1) {
    const std::int64_t n = s_.values_size;
    constexpr std::int64_t kChunk = 1 << 14;
    const int chunks = static_cast<int>((n + kChunk - 1) / kChunk);
    exec.For(chunks, 1, [&](int begin, int end, int) {
      for (int c = begin; c < end; ++c) {
        const std::int64_t lo = c * kChunk, hi = std::min(n, lo + kChunk);
        for (std::size_t t = 1; t < slots_.size(); ++t) {
          const double* src = slots_[t].values.data();
          double* dst = s0.values.data();
          for (std::int64_t i = lo; i < hi; ++i) dst[i] += src[i];
        }
      }
    });
    for (std::size_t t = 1; t < slots_.size(); ++t) {
      s0.wq += slots_[t].wq;
      s0.gc += slots_[t].gc;
      s0.u_diag += slots_[t].u_diag;
    }
  }
  b_ = s0.wq - s0.gc;
  const int C = s_.cam_dim;
  for (int blk = 0; blk < static_cast<int>(s_.block_camera.size()); ++blk) {
    double* diag_block = s0.values.data() + s_.DiagOffset(blk);
    for (int i = 0; i < C; ++i) {
      const double d = std::clamp(s0.u_diag[blk * C + i], min_diagonal, max_diagonal) / radius;
      damping_[blk * C + i] = d;
      diag_block[static_cast<std::int64_t>(i) * s_.ld + i] += d;
    }
  }
}

Status ReducedSystem::Factorize() {
  dense_factorized_ = false;
  if (s_.dim == 0) return Status::Ok();
  double* values = slots_[0].values.data();
  if (use_cholmod_) {
    for (std::size_t k = 0; k < csc_source_.size(); ++k) csc_values_[k] = values[csc_source_[k]];
    return cholmod_->Factorize(csc_values_.data());
  }
  Eigen::Map<Eigen::MatrixXd> S(values, s_.dim, s_.dim);
  auto holder = std::make_unique<DenseLlt>(S);
  if (holder->info() != Eigen::Success || !holder->matrixLLT().diagonal().allFinite()) {
    return Status::Numerical("reduced camera system (" + std::to_string(s_.dim) + "x" + std::to_string(s_.dim) +
                             ") is not positive definite (dense LLT)");
  }
  dense_llt_ = std::move(holder);
  dense_factorized_ = true;
  return Status::Ok();
}

Status ReducedSystem::Solve(const Eigen::MatrixXd& rhs, Eigen::MatrixXd* x) const {
  if (s_.dim == 0) {
    x->resize(0, rhs.cols());
    return Status::Ok();
  }
  if (use_cholmod_) {
    x->resize(s_.dim, rhs.cols());
    return cholmod_->Solve(rhs.data(), static_cast<int>(rhs.cols()), x->data());
  }
  if (!dense_factorized_) return Status::Internal("ReducedSystem::Solve without a factorisation");
  *x = dense_llt_->solve(rhs);
  return Status::Ok();
}

double ReducedSystem::LogDeterminant() const {
  if (s_.dim == 0) return 0.0;
  if (use_cholmod_) return cholmod_->LogDeterminant();
  if (!dense_factorized_) return std::nan("");
  return 2.0 * dense_llt_->matrixLLT().diagonal().array().log().sum();
}

}  // namespace attslam::kernels::ba::internal
