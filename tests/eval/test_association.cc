#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "runtime/eval/association.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

using testing::StampsOnly;
constexpr TimestampNs kMs = 1'000'000;

TEST(EvalAssociation, NearestWithinMaxDt) {
  // Ground truth at 200 Hz (every 5 ms), estimate at 20 Hz shifted by 2 ms: each estimate pose pairs with the
  // ground-truth pose 2 ms before it.
  std::vector<TimestampNs> gt_t, est_t;
  for (int k = 0; k < 200; ++k) gt_t.push_back(1000 * kMs + 5 * kMs * k);
  for (int k = 0; k < 20; ++k) est_t.push_back(1000 * kMs + 2 * kMs + 50 * kMs * k);
  auto a = AssociateByTime(StampsOnly(gt_t), StampsOnly(est_t));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(a->size(), 20u);
  for (std::size_t k = 0; k < 20; ++k) {
    EXPECT_EQ(a->pairs[k].est, k);
    EXPECT_EQ(a->pairs[k].gt, 10 * k);
  }
  EXPECT_DOUBLE_EQ(a->max_abs_dt_s, 0.002);
}

TEST(EvalAssociation, MaxDtIsInclusiveAndExcludesFartherPoses) {
  // dt exactly 10 ms pairs (evo's <=); 10 ms + 1 ns does not.
  const auto gt = StampsOnly({0, 100 * kMs, 200 * kMs});
  const auto est = StampsOnly({10 * kMs, 110 * kMs + 1, 190 * kMs});
  auto a = AssociateByTime(gt, est, 0.010);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(a->size(), 2u);
  EXPECT_EQ(a->pairs[0].est, 0u);
  EXPECT_EQ(a->pairs[0].gt, 0u);
  EXPECT_EQ(a->pairs[1].est, 2u);
  EXPECT_EQ(a->pairs[1].gt, 2u);
}

TEST(EvalAssociation, OneToOneGreedyOnSmallestDt) {
  // est 1 is 1 ms from gt 0 and takes it; est 0 (3 ms from gt 0) falls back to gt 1 at 7 ms. The pairs are listed
  // by estimate index and here cross (gt 1 before gt 0), as with TUM's associate.py: this needs both
  // trajectories sampled more densely than max_dt.
  const auto gt = StampsOnly({100 * kMs, 104 * kMs});
  const auto est = StampsOnly({97 * kMs, 101 * kMs});
  auto a = AssociateByTime(gt, est, 0.010);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 2u);
  EXPECT_EQ(a->pairs[0].est, 0u);
  EXPECT_EQ(a->pairs[0].gt, 1u);
  EXPECT_EQ(a->pairs[1].est, 1u);
  EXPECT_EQ(a->pairs[1].gt, 0u);
  EXPECT_DOUBLE_EQ(a->max_abs_dt_s, 0.007);
}

TEST(EvalAssociation, GroundTruthPoseIsNotReused) {
  // Both estimate poses are nearest to gt 0; only the closer (est 1, 1 ms) gets it, est 0 (2 ms) is left out
  // because gt 1 is 30 ms away.
  const auto gt = StampsOnly({100 * kMs, 131 * kMs});
  const auto est = StampsOnly({98 * kMs, 101 * kMs});
  auto a = AssociateByTime(gt, est, 0.010);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 1u);
  EXPECT_EQ(a->pairs[0].est, 1u);
  EXPECT_EQ(a->pairs[0].gt, 0u);
}

TEST(EvalAssociation, TiesGoToTheEarlierEstimatePose) {
  const auto gt = StampsOnly({100 * kMs});
  const auto est = StampsOnly({95 * kMs, 105 * kMs});
  auto a = AssociateByTime(gt, est, 0.010);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 1u);
  EXPECT_EQ(a->pairs[0].est, 0u);
}

TEST(EvalAssociation, EmptyTrajectoryNamesWhichAndItsFile) {
  const auto gt = StampsOnly({0, kMs}, "gt.txt");
  const auto empty = StampsOnly({}, "est.txt");
  auto a = AssociateByTime(gt, empty);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("estimate (est.txt)"), std::string::npos) << a.status().message();
  EXPECT_NE(a.status().message().find("no poses"), std::string::npos);

  auto b = AssociateByIndex(StampsOnly({}, "g.txt"), gt);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("ground truth (g.txt)"), std::string::npos) << b.status().message();
}

TEST(EvalAssociation, NoOverlapGivesBothRanges) {
  const auto gt = StampsOnly({1'000'000'000, 2'000'000'000}, "gt.txt");
  const auto est = StampsOnly({5'000'000'000, 6'500'000'000}, "est.txt");
  auto a = AssociateByTime(gt, est);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kOutOfRange);
  const std::string& m = a.status().message();
  EXPECT_NE(m.find("no overlap"), std::string::npos) << m;
  EXPECT_NE(m.find("[1.000000, 2.000000] s"), std::string::npos) << m;
  EXPECT_NE(m.find("[5.000000, 6.500000] s"), std::string::npos) << m;
  EXPECT_NE(m.find("gt.txt"), std::string::npos) << m;
  EXPECT_NE(m.find("est.txt"), std::string::npos) << m;
}

TEST(EvalAssociation, OverlapButNothingWithinMaxDt) {
  const auto gt = StampsOnly({0, 100 * kMs, 200 * kMs});
  const auto est = StampsOnly({50 * kMs, 150 * kMs});
  auto a = AssociateByTime(gt, est, 0.01);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(a.status().message().find("max_dt = 0.01 s"), std::string::npos) << a.status().message();
  // A wider window pairs them: est 0 (50 ms from gt 0 and gt 1; tie -> gt 0), est 1 -> gt 1.
  auto b = AssociateByTime(gt, est, 0.05);
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b->size(), 2u);
  EXPECT_EQ(b->pairs[0].gt, 0u);
  EXPECT_EQ(b->pairs[1].gt, 1u);
}

TEST(EvalAssociation, RejectsNonIncreasingStampsAndBadMaxDt) {
  auto a = AssociateByTime(StampsOnly({0, 10, 10}, "gt.txt"), StampsOnly({0}));
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("pose 2"), std::string::npos) << a.status().message();
  auto b = AssociateByTime(StampsOnly({0}), StampsOnly({0}), -1.0);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("max_dt"), std::string::npos);
}

TEST(EvalAssociation, ByIndexNeedsEqualCounts) {
  auto a = AssociateByIndex(StampsOnly({0, 1, 2}), StampsOnly({5, 6, 7}));
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 3u);
  EXPECT_EQ(a->pairs[2].gt, 2u);
  EXPECT_EQ(a->pairs[2].est, 2u);
  auto b = AssociateByIndex(StampsOnly({0, 1, 2}, "a.txt"), StampsOnly({0, 1}, "b.txt"));
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("has 3"), std::string::npos) << b.status().message();
  EXPECT_NE(b.status().message().find("has 2"), std::string::npos);
}

TEST(EvalAssociation, ParsePairingNames) {
  EXPECT_EQ(*ParsePairing("time"), Pairing::kByTime);
  EXPECT_EQ(*ParsePairing("index"), Pairing::kByIndex);
  EXPECT_FALSE(ParsePairing("nearest").ok());
}

}  // namespace
}  // namespace attslam::eval
