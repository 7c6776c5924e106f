#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "runtime/eval/stats.h"

namespace attslam::eval {
namespace {

TEST(EvalStats, KnownValuesOddCount) {
  const std::vector<double> e = {3, 1, 4, 1, 5};
  const ErrorStats s = ComputeStats(e);
  EXPECT_EQ(s.count, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 14.0 / 5.0);
  EXPECT_DOUBLE_EQ(s.sse, 9 + 1 + 16 + 1 + 25);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(52.0 / 5.0));
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
  // Population std: sum (e - 2.8)^2 = 0.04 + 3.24 + 1.44 + 3.24 + 4.84 = 12.8, / 5 = 2.56.
  EXPECT_NEAR(s.std, 1.6, 1e-15);
}

TEST(EvalStats, EvenCountMedianIsMeanOfMiddleValues) {
  const std::vector<double> e = {10, 2, 8, 4};
  const ErrorStats s = ComputeStats(e);
  EXPECT_DOUBLE_EQ(s.median, 6.0);
  EXPECT_DOUBLE_EQ(s.mean, 6.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(10.0));  // (16 + 16 + 4 + 4) / 4
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt((100.0 + 4 + 64 + 16) / 4));
}

TEST(EvalStats, SingleValueAndEmpty) {
  const std::vector<double> one = {0.25};
  const ErrorStats s = ComputeStats(one);
  EXPECT_EQ(s.count, 1u);
  EXPECT_DOUBLE_EQ(s.rmse, 0.25);
  EXPECT_DOUBLE_EQ(s.median, 0.25);
  EXPECT_DOUBLE_EQ(s.std, 0.0);
  EXPECT_DOUBLE_EQ(s.min, 0.25);
  EXPECT_DOUBLE_EQ(s.max, 0.25);

  const ErrorStats empty = ComputeStats({});
  EXPECT_EQ(empty.count, 0u);
  EXPECT_EQ(empty.rmse, 0.0);
  EXPECT_EQ(empty.median, 0.0);
}

TEST(EvalStats, RmseOfConstantErrors) {
  const std::vector<double> e(1000, 0.1);
  const ErrorStats s = ComputeStats(e);
  EXPECT_NEAR(s.rmse, 0.1, 1e-15);
  EXPECT_NEAR(s.std, 0.0, 1e-14);  // the mean of 1000 x 0.1 carries rounding of a few ulp
  EXPECT_NEAR(s.median, 0.1, 1e-15);
}

}  // namespace
}  // namespace attslam::eval
