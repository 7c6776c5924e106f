// The numbers of `attslam compare`'s table on hand-built runs: medians, P_i, gamma in log2 and log10, the choice of
// the reference, the averages rows and the order of the runs.
#include "runtime/eval/compare_table.h"

#include <gtest/gtest.h>

#include <cmath>

namespace attslam::eval {
namespace {

constexpr double kTol = 1e-12;

TEST(CompareTable, SummarizeTakesTheMedianMinAndMax) {
  const Spread odd = Summarize({0.3, 0.1, 0.2});
  EXPECT_EQ(odd.count, 3);
  EXPECT_DOUBLE_EQ(*odd.median, 0.2);
  EXPECT_DOUBLE_EQ(*odd.min, 0.1);
  EXPECT_DOUBLE_EQ(*odd.max, 0.3);
  // An even count: the mean of the two middle values, (2 + 3) / 2.
  const Spread even = Summarize({4.0, 1.0, 3.0, 2.0});
  EXPECT_DOUBLE_EQ(*even.median, 2.5);
  EXPECT_DOUBLE_EQ(*even.min, 1.0);
  EXPECT_DOUBLE_EQ(*even.max, 4.0);
  const Spread none = Summarize({});
  EXPECT_EQ(none.count, 0);
  EXPECT_FALSE(none.median || none.min || none.max);
}

TEST(CompareTable, SpeedGainIsTheRelativeTimeSaved) {
  EXPECT_NEAR(*SpeedGain(11.0, 9.9), 0.1, kTol);     // (11 - 9.9) / 11
  EXPECT_NEAR(*SpeedGain(12.5, 13.75), -0.1, kTol);  // slower: negative
  EXPECT_DOUBLE_EQ(*SpeedGain(5.0, 5.0), 0.0);
  EXPECT_FALSE(SpeedGain(0.0, 1.0));
  EXPECT_FALSE(SpeedGain(std::nullopt, 1.0));
  EXPECT_FALSE(SpeedGain(1.0, std::nullopt));
}

TEST(CompareTable, GammaInLog2AndLog10) {
  // The paper's MH01: beta_ORB 26.0373, beta_Attention 19.4524; its table's 0.1266 is log10 of the ratio 1.33851.
  EXPECT_NEAR(*EntropyReductionGain(26.0373, 19.4524, 10.0), 0.12662275563556, 1e-12);
  EXPECT_NEAR(*EntropyReductionGain(26.0373, 19.4524, 2.0), 0.42063168939783, 1e-12);
  EXPECT_NEAR(*EntropyReductionGain(8.0, 1.0, 2.0), 3.0, kTol);
  // Two entropies of the same sign have a positive ratio: log2(-2 / -4) = -1.
  EXPECT_NEAR(*EntropyReductionGain(-2.0, -4.0, 2.0), -1.0, kTol);
  EXPECT_FALSE(EntropyReductionGain(2.0, -4.0, 2.0));  // a negative ratio has no logarithm
  EXPECT_FALSE(EntropyReductionGain(2.0, 0.0, 2.0));   // nor an infinite one
  EXPECT_FALSE(EntropyReductionGain(0.0, 2.0, 2.0));   // nor zero
  EXPECT_FALSE(EntropyReductionGain(std::nullopt, 2.0, 10.0));
}

TEST(CompareTable, ReferenceIsNoneOffElseNoneWithTheSameEntropyMode) {
  const std::vector<CompareConfig> grid = {{"none", "off"}, {"none", "veto"}, {"centre", "off"}, {"centre", "veto"}};
  for (std::size_t c = 0; c < grid.size(); ++c) EXPECT_EQ(ReferenceConfig(grid, c), 0u) << c;
  const std::vector<CompareConfig> no_off = {
      {"none", "veto"}, {"centre", "veto"}, {"centre", "trigger"}, {"none", "trigger"}};
  EXPECT_EQ(ReferenceConfig(no_off, 0), 0u);
  EXPECT_EQ(ReferenceConfig(no_off, 1), 0u);
  EXPECT_EQ(ReferenceConfig(no_off, 2), 3u);
  EXPECT_EQ(ReferenceConfig(no_off, 3), 3u);
  EXPECT_FALSE(ReferenceConfig({{"centre", "off"}, {"salnavnet", "off"}}, 1));
}

RunRecord Ok(std::size_t seq, std::size_t config, int run, std::optional<double> rmse, std::optional<double> mean,
             double time, double keyframes, double tracked, double resets, std::optional<double> beta) {
  RunRecord r;
  r.sequence = seq;
  r.config = config;
  r.run = run;
  r.ok = true;
  r.metrics = {rmse, mean, time, keyframes, tracked, resets, beta};
  return r;
}

RunRecord Failed(std::size_t seq, std::size_t config, int run) {
  RunRecord r;
  r.sequence = seq;
  r.config = config;
  r.run = run;
  r.exit_code = 1;
  r.error = "attslam run: io error";
  return r;
}

// Sequence A has ground truth, B has none; centre fails once on A. Every expectation below is worked by hand.
CompareTable TwoSequencesTwoConfigs() {
  CompareTable t;
  t.sequences = {"A", "B"};
  t.configs = {{"none", "off"}, {"centre", "off"}};
  t.runs = {
      Ok(0, 0, 0, 0.10, 0.08, 10.0, 20, 0.90, 0, 26.0373), Ok(0, 1, 0, 0.09, 0.06, 9.9, 25, 1.0, 0, 19.4524),
      Ok(0, 0, 1, 0.12, 0.09, 12.0, 22, 1.00, 1, 26.0373), Failed(0, 1, 1),
      Ok(0, 0, 2, 0.11, 0.07, 11.0, 21, 0.95, 0, 26.0373), Ok(0, 1, 2, 0.07, 0.05, 9.9, 27, 1.0, 0, 19.4524),
      Ok(1, 0, 0, {}, {}, 20.0, 10, 0.5, 2, {}),           Ok(1, 1, 0, {}, {}, 14.7, 12, 0.6, 1, 7.7),
      Ok(1, 0, 1, {}, {}, 22.0, 10, 0.5, 2, {}),           Ok(1, 1, 1, {}, {}, 14.7, 12, 0.6, 1, 7.7),
      Ok(1, 0, 2, {}, {}, 21.0, 10, 0.5, 2, {}),           Ok(1, 1, 2, {}, {}, 14.7, 12, 0.6, 1, 7.7),
  };
  BuildCompareRows(t);
  return t;
}

TEST(CompareTable, RowsAreMediansOfTheRunsThatFinished) {
  const CompareTable t = TwoSequencesTwoConfigs();
  ASSERT_EQ(t.rows.size(), 4u);
  const CompareRow& a_none = t.rows[0];
  EXPECT_EQ(a_none.sequence, "A");
  EXPECT_EQ(a_none.config, (CompareConfig{"none", "off"}));
  EXPECT_EQ(a_none.runs, 3);
  EXPECT_EQ(a_none.failed, 0);
  EXPECT_DOUBLE_EQ(*a_none.ate_rmse_m.median, 0.11);
  EXPECT_DOUBLE_EQ(*a_none.ate_rmse_m.min, 0.10);
  EXPECT_DOUBLE_EQ(*a_none.ate_rmse_m.max, 0.12);
  EXPECT_DOUBLE_EQ(*a_none.ate_mean_m.median, 0.08);
  EXPECT_DOUBLE_EQ(*a_none.mean_tracking_ms.median, 11.0);
  EXPECT_DOUBLE_EQ(*a_none.keyframes.median, 21.0);
  EXPECT_DOUBLE_EQ(*a_none.tracked_ratio.median, 0.95);
  EXPECT_DOUBLE_EQ(*a_none.resets.median, 0.0);
  EXPECT_DOUBLE_EQ(*a_none.p_i, 0.0);  // the reference against itself
  EXPECT_DOUBLE_EQ(*a_none.gamma_log10, 0.0);

  // Two of three runs: the median of two is their mean.
  const CompareRow& a_centre = t.rows[1];
  EXPECT_EQ(a_centre.runs, 3);
  EXPECT_EQ(a_centre.failed, 1);
  EXPECT_EQ(a_centre.ate_rmse_m.count, 2);
  EXPECT_NEAR(*a_centre.ate_rmse_m.median, 0.08, kTol);
  EXPECT_DOUBLE_EQ(*a_centre.ate_rmse_m.min, 0.07);
  EXPECT_DOUBLE_EQ(*a_centre.ate_rmse_m.max, 0.09);
  EXPECT_NEAR(*a_centre.ate_mean_m.median, 0.055, kTol);
  EXPECT_DOUBLE_EQ(*a_centre.keyframes.median, 26.0);
  EXPECT_NEAR(*a_centre.p_i, 0.1, kTol);  // (11 - 9.9) / 11
  EXPECT_NEAR(*a_centre.gamma_log10, 0.12662275563556, 1e-12);
  EXPECT_NEAR(*a_centre.gamma_log2, 0.42063168939783, 1e-12);

  // B has no ground truth and its baseline no beta: no ATE, no gamma, but P_i = (21 - 14.7) / 21 = 0.3.
  const CompareRow& b_none = t.rows[2];
  const CompareRow& b_centre = t.rows[3];
  EXPECT_EQ(b_none.sequence, "B");
  EXPECT_FALSE(b_none.ate_rmse_m.median);
  EXPECT_FALSE(b_none.beta.median);
  EXPECT_DOUBLE_EQ(*b_none.mean_tracking_ms.median, 21.0);
  EXPECT_FALSE(b_centre.ate_mean_m.median);
  EXPECT_NEAR(*b_centre.p_i, 0.3, kTol);
  EXPECT_DOUBLE_EQ(*b_centre.beta.median, 7.7);
  EXPECT_FALSE(b_centre.gamma_log2);
  EXPECT_FALSE(b_centre.gamma_log10);
}

TEST(CompareTable, AveragesRowIsTheMeanOverSequencesWhenEverySequenceHasTheValue) {
  const CompareTable t = TwoSequencesTwoConfigs();
  ASSERT_EQ(t.averages.size(), 2u);
  const CompareRow& none = t.averages[0];
  EXPECT_EQ(none.sequence, "average");
  EXPECT_EQ(none.config, (CompareConfig{"none", "off"}));
  EXPECT_EQ(none.runs, 6);
  EXPECT_EQ(none.failed, 0);
  EXPECT_FALSE(none.ate_rmse_m.median);                   // B has no ATE: no average over A alone
  EXPECT_DOUBLE_EQ(*none.mean_tracking_ms.median, 16.0);  // (11 + 21) / 2
  EXPECT_DOUBLE_EQ(*none.keyframes.median, 15.5);         // (21 + 10) / 2
  EXPECT_DOUBLE_EQ(*none.tracked_ratio.median, 0.725);    // (0.95 + 0.5) / 2
  EXPECT_DOUBLE_EQ(*none.resets.median, 1.0);             // (0 + 2) / 2
  EXPECT_DOUBLE_EQ(*none.p_i, 0.0);
  EXPECT_FALSE(none.beta.median);
  EXPECT_FALSE(none.gamma_log10);

  const CompareRow& centre = t.averages[1];
  EXPECT_EQ(centre.runs, 6);
  EXPECT_EQ(centre.failed, 1);
  EXPECT_NEAR(*centre.mean_tracking_ms.median, 12.3, kTol);  // (9.9 + 14.7) / 2
  EXPECT_NEAR(*centre.p_i, 0.2, kTol);                       // (0.1 + 0.3) / 2
  EXPECT_DOUBLE_EQ(*centre.keyframes.median, 19.0);          // (26 + 12) / 2
  EXPECT_DOUBLE_EQ(*centre.tracked_ratio.median, 0.8);       // (1.0 + 0.6) / 2
  EXPECT_DOUBLE_EQ(*centre.resets.median, 0.5);
  EXPECT_NEAR(*centre.beta.median, 13.5762, kTol);  // (19.4524 + 7.7) / 2
  EXPECT_FALSE(centre.gamma_log10);                 // B's gamma is undefined
}

TEST(CompareTable, ScheduleRotatesTheStartingConfigurationEveryRound) {
  // One sequence, three configurations: round k starts at configuration k.
  const std::vector<ScheduledRun> one = CompareSchedule(1, 3, 3);
  const std::vector<ScheduledRun> expected_one = {{0, 0, 0}, {0, 1, 0}, {0, 2, 0}, {0, 1, 1}, {0, 2, 1},
                                                  {0, 0, 1}, {0, 2, 2}, {0, 0, 2}, {0, 1, 2}};
  EXPECT_EQ(one, expected_one);
  // Two sequences, two configurations: each round visits every sequence, each with the round's starting point.
  const std::vector<ScheduledRun> two = CompareSchedule(2, 2, 2);
  const std::vector<ScheduledRun> expected_two = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0},
                                                  {0, 1, 1}, {0, 0, 1}, {1, 1, 1}, {1, 0, 1}};
  EXPECT_EQ(two, expected_two);
  // More rounds than configurations wrap around: round 2 of two configurations starts at 0 again.
  EXPECT_EQ(CompareSchedule(1, 2, 3)[4], (ScheduledRun{0, 0, 2}));
  EXPECT_TRUE(CompareSchedule(1, 0, 3).empty());
  EXPECT_TRUE(CompareSchedule(1, 2, 0).empty());
}

}  // namespace
}  // namespace attslam::eval
