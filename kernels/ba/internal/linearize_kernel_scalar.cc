// The pinhole linearisation kernel compiled for scalar (the reference). See linearize_kernel.h.
#include <cstdint>

#include "kernels/ba/internal/linearize_kernel.h"
#include "kernels/ba/internal/schur_kernel.h"

namespace attslam::kernels::ba::internal {
namespace scalar_impl {
#include "kernels/ba/internal/linearize_kernel_impl.h"
}  // namespace scalar_impl

double f64_linearize_pinhole__scalar(const PinholeLinearizeInput& in, int begin, int end) {
  return scalar_impl::LinearizePinholePoints(in, begin, end);
}
PinholeEvaluateSums f64_evaluate_pinhole__scalar(const PinholeEvaluateInput& in, int begin, int end) {
  return scalar_impl::EvaluatePinholePoints(in, begin, end);
}

}  // namespace attslam::kernels::ba::internal
