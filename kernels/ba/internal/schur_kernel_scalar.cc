// The per-point Schur elimination kernels compiled for scalar. See schur_kernel.h.
#include <cstdint>

#include "kernels/ba/internal/schur_kernel.h"

namespace attslam::kernels::ba::internal {
namespace scalar_impl {
#include "kernels/ba/internal/schur_kernel_impl.h"
}  // namespace scalar_impl

int f64_schur_eliminate_2x3x6__scalar(const SchurInput& in, int begin, int end, const SchurOutput& out) {
  return scalar_impl::EliminatePoints<6>(in, begin, end, out);
}
int f64_schur_eliminate_2x3x9__scalar(const SchurInput& in, int begin, int end, const SchurOutput& out) {
  return scalar_impl::EliminatePoints<9>(in, begin, end, out);
}
int f64_schur_eliminate_2x3xn__scalar(const SchurInput& in, int begin, int end, const SchurOutput& out) {
  return scalar_impl::EliminatePoints<0>(in, begin, end, out);
}

}  // namespace attslam::kernels::ba::internal

namespace attslam::kernels::ba::internal {

SchurKernels SelectSchurKernels(Isa isa) {
  ATTSLAM_CHECK(IsaSupported(isa));
  switch (isa) {
#if defined(__x86_64__)
    case Isa::kAvx2:
      return {Isa::kAvx2, &f64_schur_eliminate_2x3x6__avx2, &f64_schur_eliminate_2x3x9__avx2,
              &f64_schur_eliminate_2x3xn__avx2, &f64_linearize_pinhole__avx2, &f64_evaluate_pinhole__avx2};
#endif
    default:  // scalar; NEON builds use the scalar source, which GCC vectorises for NEON at -O3
      return {};
  }
}

}  // namespace attslam::kernels::ba::internal
