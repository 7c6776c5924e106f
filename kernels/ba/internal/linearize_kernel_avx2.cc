// The pinhole linearisation kernel compiled for avx2 (+FMA; this file alone gets -mavx2 -mfma): the scalar
// source with fused multiply-adds and an intrinsic back-substitution in the evaluation. See linearize_kernel.h.
#include <immintrin.h>

#include <cstdint>

#include "kernels/ba/internal/linearize_kernel.h"
#include "kernels/ba/internal/schur_kernel.h"

namespace attslam::kernels::ba::internal {
namespace avx2_impl {
#include "kernels/ba/internal/linearize_kernel_impl.h"
}  // namespace avx2_impl

double f64_linearize_pinhole__avx2(const PinholeLinearizeInput& in, int begin, int end) {
  return avx2_impl::LinearizePinholePoints(in, begin, end);
}
PinholeEvaluateSums f64_evaluate_pinhole__avx2(const PinholeEvaluateInput& in, int begin, int end) {
  return avx2_impl::EvaluatePinholePoints(in, begin, end);
}

}  // namespace attslam::kernels::ba::internal
