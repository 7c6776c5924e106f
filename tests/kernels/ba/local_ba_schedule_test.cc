// RunLocalBundleAdjustment, the one local-BA schedule (mapping runs it, bench/ba times it): the stages it runs
// are exactly Solve(Huber) + ClassifyOutliers + Solve(no kernel) + ClassifyOutliers run by hand, bit for bit; an
// interrupt between the stages, a zero-iteration second stage and a failed second stage each keep the first
// stage's estimate and say so in the summary; a failed first stage is an error that changes nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <string>

#include "kernels/ba/bundle_adjuster.h"
#include "tests/kernels/ba/ba_test_util.h"

namespace attslam::kernels::ba {
namespace {

// A local window with 10 % corrupted observations, so both stages and both classifications have work to do.
Problem Window() {
  SyntheticOptions o;
  o.num_free_cameras = 6;
  o.num_fixed_cameras = 3;
  o.num_points = 300;
  o.corrupted_fraction = 0.1;
  o.seed = 11;
  return MakeSyntheticProblem(o).initial;
}

// Bitwise equality of the estimates and outlier flags (EXPECT_EQ on doubles: the same operations in the same
// order give the same bits).
void ExpectSameEstimate(const Problem& a, const Problem& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (std::size_t c = 0; c < a.cameras.size(); ++c) {
    EXPECT_EQ(a.cameras[c].q_c_w.coeffs(), b.cameras[c].q_c_w.coeffs()) << "camera " << c;
    EXPECT_EQ(a.cameras[c].t_c_w, b.cameras[c].t_c_w) << "camera " << c;
  }
  for (std::size_t j = 0; j < a.points.size(); ++j) EXPECT_EQ(a.points[j].p_w, b.points[j].p_w) << "point " << j;
  for (std::size_t o = 0; o < a.observations.size(); ++o) {
    EXPECT_EQ(a.observations[o].outlier, b.observations[o].outlier) << "observation " << o;
  }
}

int CountOutliers(const Problem& p) {
  int n = 0;
  for (const Observation& o : p.observations) n += o.outlier ? 1 : 0;
  return n;
}

// The first stage by hand: Huber at options.huber_delta for first_iterations, then the classification.
Problem FirstStageByHand(const LocalBaOptions& options, Problem p) {
  SolverOptions first = options.solver;
  first.huber_delta = options.huber_delta;
  first.max_iterations = options.first_iterations;
  EXPECT_TRUE(Solve(first, &p).ok());
  ClassifyOutliers(options.chi2_threshold, &p);
  return p;
}

TEST(LocalBaSchedule, IsBothStagesAsRunByHand) {
  const LocalBaOptions options;
  Problem by_hand = FirstStageByHand(options, Window());
  const int outliers_after_first = CountOutliers(by_hand);
  SolverOptions second = options.solver;
  second.huber_delta = 0.0;
  second.max_iterations = options.second_iterations;
  Result<SolverSummary> s2 = Solve(second, &by_hand);
  ASSERT_TRUE(s2.ok());
  ClassifyOutliers(options.chi2_threshold, &by_hand);

  for (const bool with_flag : {false, true}) {
    const std::atomic<bool> not_raised{false};
    Problem p = Window();
    Result<LocalBaSummary> s = RunLocalBundleAdjustment(options, &p, with_flag ? &not_raised : nullptr);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_EQ(s->second_stage, SecondStage::kRan);
    EXPECT_TRUE(s->second_status.ok());
    EXPECT_EQ(s->outliers_after_first, outliers_after_first);
    EXPECT_EQ(s->outliers_final, CountOutliers(by_hand));
    EXPECT_GT(s->outliers_final, 0);
    EXPECT_EQ(s->second.iterations, s2->iterations);
    EXPECT_EQ(s->second.final_cost, s2->final_cost);
    ExpectSameEstimate(p, by_hand);
  }
}

TEST(LocalBaSchedule, ARaisedInterruptStopsAfterTheFirstStage) {
  const LocalBaOptions options;
  const Problem first_only = FirstStageByHand(options, Window());
  const std::atomic<bool> raised{true};
  Problem p = Window();
  Result<LocalBaSummary> s = RunLocalBundleAdjustment(options, &p, &raised);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->second_stage, SecondStage::kInterrupted);
  EXPECT_TRUE(s->second_status.ok());
  EXPECT_EQ(s->second.iterations, 0);  // default summary: nothing ran
  EXPECT_EQ(s->outliers_final, s->outliers_after_first);
  EXPECT_EQ(s->outliers_final, CountOutliers(first_only));
  ExpectSameEstimate(p, first_only);
}

TEST(LocalBaSchedule, ZeroSecondIterationsIsAOneStageSchedule) {
  // The initial two-view BA of a map: first_iterations with Huber and the classification, nothing more.
  LocalBaOptions options;
  options.first_iterations = 20;
  options.second_iterations = 0;
  const Problem first_only = FirstStageByHand(options, Window());
  const std::atomic<bool> raised{true};  // skipping wins over the interrupt: nothing was left to interrupt
  Problem p = Window();
  Result<LocalBaSummary> s = RunLocalBundleAdjustment(options, &p, &raised);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->second_stage, SecondStage::kSkipped);
  EXPECT_EQ(s->outliers_final, s->outliers_after_first);
  ExpectSameEstimate(p, first_only);
}

TEST(LocalBaSchedule, AFailedSecondStageKeepsTheFirstStageEstimate) {
  // chi2_threshold so small that every noisy observation is an outlier after the first stage: the second stage
  // has no active observation, so Solve refuses it ("no active observations ... all outliers").
  LocalBaOptions options;
  options.chi2_threshold = 1e-12;
  const Problem first_only = FirstStageByHand(options, Window());
  ASSERT_EQ(CountOutliers(first_only), static_cast<int>(first_only.observations.size()));
  Problem p = Window();
  Result<LocalBaSummary> s = RunLocalBundleAdjustment(options, &p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->second_stage, SecondStage::kFailed);
  EXPECT_EQ(s->second_status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s->second_status.message().find("second stage"), std::string::npos) << s->second_status.message();
  EXPECT_NE(s->second_status.message().find("all outliers"), std::string::npos) << s->second_status.message();
  EXPECT_EQ(s->outliers_final, static_cast<int>(p.observations.size()));
  EXPECT_GT(s->first.iterations, 0);
  ExpectSameEstimate(p, first_only);
}

TEST(LocalBaSchedule, AFailedFirstStageIsAnErrorAndChangesNothing) {
  Problem p = testing::SmallProblem(CameraModel::kPinhole, 3, 1, 10, 1);
  for (Camera& c : p.cameras) c.fixed = true;
  for (Point& pt : p.points) pt.fixed = true;
  const Problem before = p;
  Result<LocalBaSummary> s = RunLocalBundleAdjustment(LocalBaOptions{}, &p);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("no free parameters"), std::string::npos) << s.status().message();
  ExpectSameEstimate(p, before);
}

TEST(LocalBaSchedule, ReusedBundleAdjusterRunsTheSameSchedule) {
  // What mapping holds (one BundleAdjuster across keyframes) and what the free function makes per call agree.
  const LocalBaOptions options;
  BundleAdjuster ba;
  Problem warm = testing::SmallProblem(CameraModel::kPinhole, 4, 2, 80, 3);
  ASSERT_TRUE(ba.RunLocalBundleAdjustment(options, &warm).ok());
  Problem a = Window(), b = Window();
  ASSERT_TRUE(ba.RunLocalBundleAdjustment(options, &a).ok());
  ASSERT_TRUE(RunLocalBundleAdjustment(options, &b).ok());
  ExpectSameEstimate(a, b);
}

TEST(LocalBaSchedule, InvalidOptionsNameTheField) {
  LocalBaOptions options;
  options.second_iterations = -1;
  Problem p = Window();
  Result<LocalBaSummary> s = RunLocalBundleAdjustment(options, &p);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("second_iterations"), std::string::npos) << s.status().message();
}

}  // namespace
}  // namespace attslam::kernels::ba
