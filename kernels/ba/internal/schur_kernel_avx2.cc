// The per-point Schur elimination kernels compiled for avx2 (+FMA; this file alone gets -mavx2 -mfma). See
// schur_kernel.h.
#include <immintrin.h>

#include <cstdint>

#include "kernels/ba/internal/schur_kernel.h"

namespace attslam::kernels::ba::internal {
namespace avx2_impl {
#include "kernels/ba/internal/schur_kernel_impl.h"
}  // namespace avx2_impl

int f64_schur_eliminate_2x3x6__avx2(const SchurInput& in, int begin, int end, const SchurOutput& out) {
  return avx2_impl::EliminatePoints<6>(in, begin, end, out);
}
int f64_schur_eliminate_2x3x9__avx2(const SchurInput& in, int begin, int end, const SchurOutput& out) {
  return avx2_impl::EliminatePoints<9>(in, begin, end, out);
}
int f64_schur_eliminate_2x3xn__avx2(const SchurInput& in, int begin, int end, const SchurOutput& out) {
  return avx2_impl::EliminatePoints<0>(in, begin, end, out);
}

}  // namespace attslam::kernels::ba::internal
