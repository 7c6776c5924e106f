// The real BAL problems of ../shared/data/bal (README there): initial costs as recomputed independently, and the
// solve of problem-49-7776-pre reaching Ceres's final cost (Ceres 2.1 SPARSE_SCHUR: 8.509125e5 -> 1.334432e4).
#include <gtest/gtest.h>

#include "kernels/ba/bal_reader.h"
#include "kernels/ba/bundle_adjuster.h"
#include "tests/support/test_data.h"

namespace attslam::kernels::ba {
namespace {

TEST(BaBalData, Ladybug49SolvesToCeresCost) {
  ATTSLAM_REQUIRE_SHARED_DATA(path, "bal/problem-49-7776-pre.txt");
  Result<Problem> p = ReadBalProblem(path.string());
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->cameras.size(), 49u);
  EXPECT_EQ(p->points.size(), 7776u);
  EXPECT_EQ(p->observations.size(), 31843u);
  SolverOptions o;
  o.num_threads = 2;
  Result<SolverSummary> s = Solve(o, &*p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_NEAR(s->initial_cost, 850912.4606808372, 1e-7 * 850912.4606808372);
  EXPECT_TRUE(s->converged()) << s->message;
  EXPECT_LE(s->final_cost, 1.3345e4);
  EXPECT_GE(s->final_cost, 1.3300e4);  // not below what any optimiser has found
  EXPECT_LE(s->iterations, 50);
  EXPECT_EQ(s->linear_solver_used, LinearSolverType::kDense);  // 441 rows: small
}

TEST(BaBalData, Ladybug49SameResultWithCholmodAndDynamicBlocks) {
  ATTSLAM_REQUIRE_SHARED_DATA(path, "bal/bal-ladybug-problem-49-7776-pre-shrink-1800.txt");
  Result<Problem> p = ReadBalProblem(path.string());
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->observations.size(), 10863u);
  double final_cost[2] = {0.0, 0.0};
  for (int variant = 0; variant < 2; ++variant) {
    Problem q = *p;
    SolverOptions o;
    o.num_threads = 2;
    o.linear_solver = variant == 0 ? LinearSolverType::kDense : LinearSolverType::kCholmod;
    o.force_dynamic_block_sizes = variant == 1;
    Result<SolverSummary> s = Solve(o, &q);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_NEAR(s->initial_cost, 234519.7985702358, 1e-7 * 234519.7985702358);
    EXPECT_TRUE(s->converged()) << s->message;
    final_cost[variant] = s->final_cost;
  }
  // scipy's TRF reaches 3.0014e3 on this problem (README); both paths reach it and agree.
  EXPECT_LE(final_cost[0], 3.0015e3);
  EXPECT_NEAR(final_cost[0], final_cost[1], 1e-6 * final_cost[0]);
}

}  // namespace
}  // namespace attslam::kernels::ba
