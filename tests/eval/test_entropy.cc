#include "runtime/eval/entropy.h"

#include <gtest/gtest.h>

#include <cmath>

namespace attslam::eval {
namespace {

TEST(Entropy, GaussianEntropyOfAPoseCovariance) {
  // Sigma = diag(1e-6, ...): ln|Sigma| = 6 ln(1e-6) = -82.893; H = 3 (1 + ln 2 pi) - 41.447 = 8.5136 - 41.4465.
  const double log_det = 6 * std::log(1e-6);
  EXPECT_NEAR(GaussianEntropy(log_det), 8.513631 - 41.446531, 1e-6);
  // The identity covariance leaves the constant: 0.5 m (1 + ln 2 pi), 1.418939 nats per dimension.
  EXPECT_NEAR(GaussianEntropy(0.0), 8.513631, 1e-6);
  EXPECT_NEAR(GaussianEntropy(0.0, 1), 1.418939, 1e-6);
}

TEST(Entropy, RatioAgainstTheFirstStep) {
  // First step well constrained (H = -40), the current motion less certain (H = -30): alpha = 0.75.
  EXPECT_DOUBLE_EQ(EntropyRatio(-30.0, -40.0), 0.75);
  EXPECT_DOUBLE_EQ(EntropyRatio(-40.0, -40.0), 1.0);
  EXPECT_TRUE(std::isnan(EntropyRatio(-30.0, 0.0)));
}

}  // namespace
}  // namespace attslam::eval
