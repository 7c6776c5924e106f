#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "runtime/eval/association.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

using testing::StampsOnly;
constexpr TimestampNs kMs = 1'000'000;

// evo's matching_time_indices / associate_trajectories written as evo writes them (evo/core/sync.py): for every
// short row in order, a linear scan for the first minimum of |t_long + off_long - t_short| (numpy's argmin), kept
// when <= max_diff. O(n m), independent of the sorted search in association.cc. In ns, so exact.
std::vector<PosePair> EvoPairs(const Trajectory& gt, const Trajectory& est, TimestampNs max_diff_ns,
                               TimestampNs offset_ns) {
  const bool snd_longer = est.size() > gt.size();
  const Trajectory& shorter = snd_longer ? gt : est;
  const Trajectory& longer = snd_longer ? est : gt;
  // evo adds offset_2 to the long one's stamps when the estimate is long, and -offset_2 when the ground truth is.
  const TimestampNs offset_long = snd_longer ? offset_ns : -offset_ns;
  std::vector<PosePair> pairs;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    std::size_t best = 0;
    TimestampNs best_diff = -1;
    for (std::size_t j = 0; j < longer.size(); ++j) {
      const TimestampNs diff = std::abs(longer.poses[j].t_ns + offset_long - shorter.poses[i].t_ns);
      if (best_diff < 0 || diff < best_diff) {
        best = j;
        best_diff = diff;
      }
    }
    if (best_diff <= max_diff_ns) pairs.push_back(snd_longer ? PosePair{i, best} : PosePair{best, i});
  }
  return pairs;
}

void ExpectPairs(const Association& a, const std::vector<PosePair>& expected) {
  ASSERT_EQ(a.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(a.pairs[k].gt, expected[k].gt) << "pair " << k;
    EXPECT_EQ(a.pairs[k].est, expected[k].est) << "pair " << k;
  }
}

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

TEST(EvalAssociation, NotOneToOneAGroundTruthPoseServesSeveralEstimatePoses) {
  // Equal counts: the ground truth is "long", so each estimate row takes its nearest ground-truth row.
  // est 0 at 97 ms: |97-100| = 3, |97-104| = 7 -> gt 0; est 1 at 101 ms: 1 vs 3 -> gt 0 again. (The greedy
  // one-to-one rule of TUM's associate.py, used before, gave est 0 -> gt 1 at 7 ms.)
  const auto gt = StampsOnly({100 * kMs, 104 * kMs});
  const auto est = StampsOnly({97 * kMs, 101 * kMs});
  auto a = AssociateByTime(gt, est, 0.010);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 2u);
  EXPECT_EQ(a->pairs[0].est, 0u);
  EXPECT_EQ(a->pairs[0].gt, 0u);
  EXPECT_EQ(a->pairs[1].est, 1u);
  EXPECT_EQ(a->pairs[1].gt, 0u);
  EXPECT_DOUBLE_EQ(a->max_abs_dt_s, 0.003);
  EXPECT_FALSE(a->follows_gt_rows);
}

TEST(EvalAssociation, TiesGoToTheFirstRowInFileOrder) {
  // The estimate is longer (2 > 1), so the ground-truth row looks up the estimate: 95 and 105 ms are both 5 ms
  // from 100 ms and numpy's argmin takes the first, est 0.
  const auto gt = StampsOnly({100 * kMs});
  const auto est = StampsOnly({95 * kMs, 105 * kMs});
  auto a = AssociateByTime(gt, est, 0.010);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 1u);
  EXPECT_EQ(a->pairs[0].gt, 0u);
  EXPECT_EQ(a->pairs[0].est, 0u);
  EXPECT_TRUE(a->follows_gt_rows);
  // The first in FILE order, not the earlier stamp: with the rows swapped the tie goes to the 105 ms row.
  auto b = AssociateByTime(gt, StampsOnly({105 * kMs, 95 * kMs}), 0.010);
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b->size(), 1u);
  EXPECT_EQ(b->pairs[0].est, 0u);
  // Equal stamps: the first of the rows holding it (est 1 of 3 rows stamped 100 ms, after one at 50 ms).
  auto c = AssociateByTime(gt, StampsOnly({50 * kMs, 100 * kMs, 100 * kMs, 100 * kMs}), 0.010);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->size(), 1u);
  EXPECT_EQ(c->pairs[0].est, 1u);
}

TEST(EvalAssociation, RepeatedEstimateStampsAfterAResetPairAsEvo) {
  // ORB-SLAM after a reset: the estimate (5 rows) writes 1.10 s twice and goes back to 1.05 s. It is longer than
  // the ground truth (3 rows), so the ground-truth rows look up the estimate in their order:
  //   gt 0 at 1.00: est 0 (dt 0);  gt 1 at 1.10: est 1 and est 2 (dt 0) -> the first, est 1;
  //   gt 2 at 1.20: est 3 at 1.205 (5 ms; est 4 at 1.05 is 150 ms away).
  const TimestampNs s = 1'000'000'000;
  const auto gt = StampsOnly({s, s + 100 * kMs, s + 200 * kMs});
  const auto est = StampsOnly({s, s + 100 * kMs, s + 100 * kMs, s + 205 * kMs, s + 50 * kMs});
  auto a = AssociateByTime(gt, est, 0.010);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ExpectPairs(*a, {{0, 0}, {1, 1}, {2, 3}});
  EXPECT_TRUE(a->follows_gt_rows);
  EXPECT_DOUBLE_EQ(a->max_abs_dt_s, 0.005);
  const StampDisorder d = CountStampDisorder(est);
  EXPECT_EQ(d.repeated, 1u);      // the second 1.10 s
  EXPECT_EQ(d.out_of_order, 1u);  // 1.05 s after 1.205 s
  EXPECT_FALSE(CountStampDisorder(gt).any());
}

TEST(EvalAssociation, UnsortedGroundTruthLongerThanTheEstimate) {
  // Ground truth rows 2.0, 2.2, 2.1, 2.2, 2.3, 2.05 s (unsorted, 2.2 twice); estimate 2.1, 2.2, 2.075 s. The
  // ground truth is longer, so each estimate row, in order, takes its nearest ground-truth row:
  //   est 0 at 2.1: gt 2 (dt 0);  est 1 at 2.2: gt 1 and gt 3 (dt 0) -> gt 1, the first in file order;
  //   est 2 at 2.075: gt 2 (2.1) and gt 5 (2.05) both 25 ms -> gt 2 (row 2 comes before row 5).
  const TimestampNs s = 2'000'000'000;
  const auto gt = StampsOnly({s, s + 200 * kMs, s + 100 * kMs, s + 200 * kMs, s + 300 * kMs, s + 50 * kMs});
  const auto est = StampsOnly({s + 100 * kMs, s + 200 * kMs, s + 75 * kMs});
  auto a = AssociateByTime(gt, est, 0.025);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ExpectPairs(*a, {{2, 0}, {1, 1}, {2, 2}});
  EXPECT_FALSE(a->follows_gt_rows);
  EXPECT_DOUBLE_EQ(a->max_abs_dt_s, 0.025);
  // 25 ms is exactly max_dt above; 1 ns less drops the third pair.
  auto b = AssociateByTime(gt, est, 0.024999999);
  ASSERT_TRUE(b.ok());
  ExpectPairs(*b, {{2, 0}, {1, 1}});
  const StampDisorder d = CountStampDisorder(gt);
  EXPECT_EQ(d.repeated, 1u);      // row 3 repeats 2.2 s
  EXPECT_EQ(d.out_of_order, 2u);  // 2.1 after 2.2, 2.05 after 2.3
}

TEST(EvalAssociation, OffsetIsAddedToTheEstimate) {
  // The estimate's clock runs 0.5 s behind: est + 0.5 s meets the ground truth. With both directions of "long".
  const auto gt = StampsOnly({1000 * kMs, 1100 * kMs, 1200 * kMs});
  const auto est = StampsOnly({600 * kMs, 703 * kMs});
  auto none = AssociateByTime(gt, est, 0.010);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("offset 0 s"), std::string::npos) << none.status().message();
  auto a = AssociateByTime(gt, est, 0.010, 0.5);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ExpectPairs(*a, {{1, 0}, {2, 1}});  // 1.1 vs 0.6 + 0.5 (dt 0), 1.2 vs 1.203 (3 ms)
  EXPECT_DOUBLE_EQ(a->offset_s, 0.5);
  EXPECT_NEAR(a->max_abs_dt_s, 0.003, 1e-12);
  // Estimate longer: evo subtracts nothing from it but shifts it the same way (same dt).
  const auto est_long = StampsOnly({500 * kMs, 600 * kMs, 650 * kMs, 700 * kMs});
  auto b = AssociateByTime(gt, est_long, 0.010, 0.5);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ExpectPairs(*b, {{0, 0}, {1, 1}, {2, 3}});
  auto c = AssociateByTime(gt, est_long, 0.010, -0.5);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(c.status().message().find("offset -0.5 s"), std::string::npos) << c.status().message();
}

TEST(EvalAssociation, MatchesEvoLoopOnRandomTrajectoriesWithTiesAndRepeats) {
  // Stamps drawn from a coarse grid (many exact ties and repeats, any order), lengths either way round, and
  // offsets: every pairing equals the brute-force evo loop above.
  std::mt19937 rng(20261222);
  std::uniform_int_distribution<int> length(1, 12), grid(0, 20), offset_steps(-4, 4), max_steps(0, 3);
  std::size_t compared = 0, paired = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<TimestampNs> gt_t(static_cast<std::size_t>(length(rng))), est_t(static_cast<std::size_t>(length(rng)));
    for (TimestampNs& t : gt_t) t = 5 * kMs * grid(rng);
    for (TimestampNs& t : est_t) t = 5 * kMs * grid(rng);
    const TimestampNs offset_ns = 5 * kMs * offset_steps(rng);
    const TimestampNs max_ns = 5 * kMs * max_steps(rng);
    const Trajectory gt = StampsOnly(gt_t), est = StampsOnly(est_t);
    const std::vector<PosePair> expected = EvoPairs(gt, est, max_ns, offset_ns);
    auto a = AssociateByTime(gt, est, NsToSeconds(max_ns), NsToSeconds(offset_ns));
    if (expected.empty()) {
      ASSERT_FALSE(a.ok()) << "trial " << trial;
      EXPECT_EQ(a.status().code(), StatusCode::kOutOfRange);
      continue;
    }
    ASSERT_TRUE(a.ok()) << "trial " << trial << ": " << a.status().ToString();
    ExpectPairs(*a, expected);
    ++compared;
    paired += expected.size();
  }
  EXPECT_GT(compared, 1000u);  // most trials pair something, so the comparison is not vacuous
  EXPECT_GT(paired, 5000u);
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
  EXPECT_NE(a.status().message().find("offset 0 s"), std::string::npos) << a.status().message();
  // A wider window pairs them: est 0 (50 ms from gt 0 and gt 1; tie -> gt 0), est 1 -> gt 1.
  auto b = AssociateByTime(gt, est, 0.05);
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b->size(), 2u);
  EXPECT_EQ(b->pairs[0].gt, 0u);
  EXPECT_EQ(b->pairs[1].gt, 1u);
}

TEST(EvalAssociation, RepeatedStampsArePairedAndBadMaxDtOrOffsetRejected) {
  // gt {0, 10, 10} ns is long (3 > 1); est 0 at 0 ns pairs with gt 0.
  auto a = AssociateByTime(StampsOnly({0, 10, 10}, "gt.txt"), StampsOnly({0}));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(a->size(), 1u);
  EXPECT_EQ(a->pairs[0].gt, 0u);
  auto b = AssociateByTime(StampsOnly({0}), StampsOnly({0}), -1.0);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("max_dt"), std::string::npos);
  auto c = AssociateByTime(StampsOnly({0}), StampsOnly({0}), 0.01, std::nan(""));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("offset"), std::string::npos) << c.status().message();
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
