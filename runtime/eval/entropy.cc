#include "runtime/eval/entropy.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace attslam::eval {

double GaussianEntropy(double log_det_covariance, int dof) {
  return 0.5 * dof * (1.0 + std::log(2.0 * std::numbers::pi)) + 0.5 * log_det_covariance;
}

double EntropyRatio(double h_current, double h_first) {
  if (h_first == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return h_current / h_first;
}

}  // namespace attslam::eval
