// The entropy-ratio keyframe criterion: the verdict rules of each mode on hand-picked alphas (both sides of the
// threshold and on it), the bookkeeping of H_{k+1} across keyframes, and the criterion acting through
// KeyFrameInserter on ORB-SLAM's rules.
//
// Entropies below: H = 3 (1 + ln 2 pi) + 0.5 ln|Sigma| = 8.513631199 + 0.5 ln|Sigma| (m = 6).
//   ln|Sigma| = -80 -> H = -31.486368801        ln|Sigma| = -74 -> H = -28.486368801
//   ln|Sigma| = -62 -> H = -22.486368801        ln|Sigma| = -90 -> H = -36.486368801
// so against H_{k+1} = -31.486368801: alpha = 0.904720674 (-74), 0.714162022 (-62), 1.158798877 (-90).
#include "runtime/tracking/entropy_criterion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include "runtime/tracking/keyframe_insertion.h"
#include "runtime/tracking/tracking_state.h"

namespace attslam::tracking {
namespace {

constexpr double kTol = 1e-9;

EntropyKeyFrameOptions Mode(EntropyMode mode, double threshold = 0.9) {
  EntropyKeyFrameOptions o;
  o.mode = mode;
  o.threshold = threshold;
  return o;
}

kernels::ba::PoseOptimizerResult Solve(double log_det) {
  kernels::ba::PoseOptimizerResult r;
  r.covariance_valid = true;
  r.log_det_covariance = log_det;
  return r;
}

kernels::ba::PoseOptimizerResult Invalid() {
  kernels::ba::PoseOptimizerResult r;
  r.covariance_valid = false;
  r.log_det_covariance = -80;  // must be ignored
  return r;
}

struct Applied {
  KeyFrameVerdict verdict;
  EntropyEffect effect;
};

Applied Apply(const EntropyKeyFrameOptions& o, KeyFrameVerdict orb, std::optional<double> alpha,
              bool may_insert = true) {
  Applied a{};
  a.effect = EntropyEffect::kTriggered;  // overwritten every time
  a.verdict = ApplyEntropyCriterion(o, orb, alpha, may_insert, &a.effect);
  return a;
}

constexpr KeyFrameVerdict kNo = KeyFrameVerdict::kNo;
constexpr KeyFrameVerdict kInsert = KeyFrameVerdict::kInsert;
constexpr KeyFrameVerdict kBusy = KeyFrameVerdict::kWantedButMappingBusy;

TEST(ApplyEntropyCriterion, OffChangesNothing) {
  const EntropyKeyFrameOptions off = Mode(EntropyMode::kOff);
  for (const KeyFrameVerdict orb : {kNo, kInsert, kBusy}) {
    for (const std::optional<double> alpha : {std::optional<double>(), std::optional<double>(0.1),
                                              std::optional<double>(0.9), std::optional<double>(5.0)}) {
      const Applied a = Apply(off, orb, alpha);
      EXPECT_EQ(a.verdict, orb);
      EXPECT_EQ(a.effect, EntropyEffect::kNone);
    }
  }
}

TEST(ApplyEntropyCriterion, VetoBlocksAWantedKeyFrameAboveTheThresholdOnly) {
  const EntropyKeyFrameOptions veto = Mode(EntropyMode::kVeto);
  Applied a = Apply(veto, kInsert, 0.904720674);
  EXPECT_EQ(a.verdict, kNo);
  EXPECT_EQ(a.effect, EntropyEffect::kVetoed);
  a = Apply(veto, kInsert, 1.0);  // the first frame after the keyframe
  EXPECT_EQ(a.verdict, kNo);
  EXPECT_EQ(a.effect, EntropyEffect::kVetoed);
  a = Apply(veto, kInsert, 0.714162022);  // below: ORB-SLAM's keyframe stands
  EXPECT_EQ(a.verdict, kInsert);
  EXPECT_EQ(a.effect, EntropyEffect::kNone);
  // A veto never adds: ORB-SLAM's "no" stays "no" at any alpha.
  a = Apply(veto, kNo, 0.1);
  EXPECT_EQ(a.verdict, kNo);
  EXPECT_EQ(a.effect, EntropyEffect::kNone);
  // Mapping busy: nothing is wanted any more, so no BA interrupt; not counted (no keyframe was blocked).
  a = Apply(veto, kBusy, 0.95);
  EXPECT_EQ(a.verdict, kNo);
  EXPECT_EQ(a.effect, EntropyEffect::kNone);
  a = Apply(veto, kBusy, 0.5);
  EXPECT_EQ(a.verdict, kBusy);
  // No alpha (no covariance, no k+1 yet): the criterion abstains.
  a = Apply(veto, kInsert, std::nullopt);
  EXPECT_EQ(a.verdict, kInsert);
  EXPECT_EQ(a.effect, EntropyEffect::kNone);
}

TEST(ApplyEntropyCriterion, TriggerAddsAKeyFrameBelowTheThresholdWhereOneMayBeInserted) {
  const EntropyKeyFrameOptions trigger = Mode(EntropyMode::kTrigger);
  Applied a = Apply(trigger, kNo, 0.714162022);
  EXPECT_EQ(a.verdict, kInsert);
  EXPECT_EQ(a.effect, EntropyEffect::kTriggered);
  a = Apply(trigger, kNo, -0.2);  // H_j > 0: far less certain than k+1
  EXPECT_EQ(a.verdict, kInsert);
  EXPECT_EQ(a.effect, EntropyEffect::kTriggered);
  a = Apply(trigger, kNo, 0.714162022, /*may_insert=*/false);  // mapping busy or right after a recovery
  EXPECT_EQ(a.verdict, kNo);
  EXPECT_EQ(a.effect, EntropyEffect::kNone);
  a = Apply(trigger, kNo, 0.904720674);  // above: nothing added
  EXPECT_EQ(a.verdict, kNo);
  // A trigger never blocks: ORB-SLAM's keyframes stay at any alpha.
  a = Apply(trigger, kInsert, 1.5);
  EXPECT_EQ(a.verdict, kInsert);
  EXPECT_EQ(a.effect, EntropyEffect::kNone);
  a = Apply(trigger, kBusy, 0.5);
  EXPECT_EQ(a.verdict, kBusy);
  EXPECT_EQ(a.effect, EntropyEffect::kNone);
  a = Apply(trigger, kNo, std::nullopt);
  EXPECT_EQ(a.verdict, kNo);
}

TEST(ApplyEntropyCriterion, BothVetoesAboveAndTriggersBelow) {
  const EntropyKeyFrameOptions both = Mode(EntropyMode::kBoth);
  EXPECT_EQ(Apply(both, kInsert, 0.95).verdict, kNo);
  EXPECT_EQ(Apply(both, kInsert, 0.95).effect, EntropyEffect::kVetoed);
  EXPECT_EQ(Apply(both, kNo, 0.85).verdict, kInsert);
  EXPECT_EQ(Apply(both, kNo, 0.85).effect, EntropyEffect::kTriggered);
  EXPECT_EQ(Apply(both, kInsert, 0.85).verdict, kInsert);
  EXPECT_EQ(Apply(both, kInsert, 0.85).effect, EntropyEffect::kNone);
  EXPECT_EQ(Apply(both, kNo, 0.95).verdict, kNo);
  EXPECT_EQ(Apply(both, kNo, 0.95).effect, EntropyEffect::kNone);
}

TEST(ApplyEntropyCriterion, OnTheThresholdNeitherVetoesNorTriggers) {
  const EntropyKeyFrameOptions both = Mode(EntropyMode::kBoth, 0.9);
  EXPECT_EQ(Apply(both, kInsert, 0.9).verdict, kInsert);
  EXPECT_EQ(Apply(both, kNo, 0.9).verdict, kNo);
  EXPECT_EQ(Apply(both, kNo, 0.9).effect, EntropyEffect::kNone);
  // One ulp either side decides.
  EXPECT_EQ(Apply(both, kInsert, std::nextafter(0.9, 1.0)).verdict, kNo);
  EXPECT_EQ(Apply(both, kNo, std::nextafter(0.9, 0.0)).verdict, kInsert);
  // Another threshold moves the boundary: 0.904720674 is vetoed at 0.9, not at 0.95.
  EXPECT_EQ(Apply(Mode(EntropyMode::kVeto, 0.95), kInsert, 0.904720674).verdict, kInsert);
}

// ---------------------------------------------------------------------------------------------------------------
// EntropyReference: H_{k+1} and alpha across keyframes

TEST(EntropyReference, TheFirstFrameAfterAKeyFrameIsTheReference) {
  EntropyReference ref;
  // No keyframe yet: H is computed, alpha is not.
  FrameEntropy e = ref.Observe(5, Solve(-80));
  ASSERT_TRUE(e.h.has_value());
  EXPECT_NEAR(*e.h, -31.486368801, kTol);
  EXPECT_EQ(*e.log_det_covariance, -80);
  EXPECT_FALSE(e.alpha.has_value());
  EXPECT_FALSE(ref.h_first().has_value());

  ref.KeyFrameMade(100);
  e = ref.Observe(101, Solve(-80));  // k+1: alpha = 1 by definition
  ASSERT_TRUE(e.alpha.has_value());
  EXPECT_EQ(*e.alpha, 1.0);
  EXPECT_NEAR(*ref.h_first(), -31.486368801, kTol);
  e = ref.Observe(102, Solve(-74));
  EXPECT_NEAR(*e.h, -28.486368801, kTol);
  EXPECT_NEAR(*e.alpha, 0.904720674, kTol);
  e = ref.Observe(103, Solve(-62));
  EXPECT_NEAR(*e.alpha, 0.714162022, kTol);
  e = ref.Observe(104, Solve(-90));
  EXPECT_NEAR(*e.alpha, 1.158798877, kTol);
  // A solve without a covariance gives nothing and leaves the reference.
  e = ref.Observe(105, Invalid());
  EXPECT_FALSE(e.h.has_value());
  EXPECT_FALSE(e.log_det_covariance.has_value());
  EXPECT_FALSE(e.alpha.has_value());
  EXPECT_NEAR(*ref.h_first(), -31.486368801, kTol);
}

TEST(EntropyReference, ANewKeyFrameTakesTheReferenceAgainFromTheFirstFrameWithACovariance) {
  EntropyReference ref;
  ref.KeyFrameMade(100);
  ref.Observe(101, Solve(-80));
  // Frame 110 becomes keyframe k: it was decided against k = 100 ...
  EXPECT_NEAR(*ref.Observe(110, Solve(-62)).alpha, 0.714162022, kTol);
  ref.KeyFrameMade(110);
  EXPECT_FALSE(ref.h_first().has_value());
  // ... frame 111 has no covariance, so 112 is the new k+1.
  EXPECT_FALSE(ref.Observe(111, Invalid()).alpha.has_value());
  FrameEntropy e = ref.Observe(112, Solve(-74));
  EXPECT_EQ(*e.alpha, 1.0);
  EXPECT_NEAR(*ref.h_first(), -28.486368801, kTol);
  e = ref.Observe(113, Solve(-80));  // more certain than k+1
  EXPECT_NEAR(*e.alpha, 31.486368801 / 28.486368801, kTol);
  // The keyframe's own frame is never its k+1 (keyframe 2 of a new map is observed after KeyFrameMade).
  ref.KeyFrameMade(120);
  EXPECT_FALSE(ref.Observe(120, Solve(-80)).alpha.has_value());
  EXPECT_FALSE(ref.h_first().has_value());
  EXPECT_EQ(*ref.Observe(121, Solve(-62)).alpha, 1.0);
}

TEST(EntropyReference, ClearedWithTheMapAndSilentForANonNegativeReference) {
  EntropyReference ref;
  ref.KeyFrameMade(10);
  ref.Observe(11, Solve(-80));
  ref.Clear();
  EXPECT_FALSE(ref.h_first().has_value());
  EXPECT_FALSE(ref.Observe(12, Solve(-80)).alpha.has_value());  // no keyframe k in the new map yet
  EXPECT_FALSE(ref.h_first().has_value());
  // H_{k+1} >= 0 (ln|Sigma| >= -17.03: a first step with almost no constraint): the ratio's direction flips, so
  // no alpha while that reference lasts.
  ref.KeyFrameMade(20);
  const FrameEntropy e = ref.Observe(21, Solve(0.0));
  EXPECT_NEAR(*e.h, 8.513631199, kTol);
  EXPECT_FALSE(e.alpha.has_value());
  EXPECT_FALSE(ref.Observe(22, Solve(-80)).alpha.has_value());
  // A negative H_{k+1} against a positive H_j gives a negative alpha.
  ref.KeyFrameMade(30);
  ref.Observe(31, Solve(-80));
  EXPECT_NEAR(*ref.Observe(32, Solve(0.0)).alpha, 8.513631199 / -31.486368801, kTol);
}

// ---------------------------------------------------------------------------------------------------------------
// Through KeyFrameInserter: ORB-SLAM's rules first, then the criterion

class InserterWithEntropy : public ::testing::Test {
 protected:
  InserterWithEntropy() {
    ref_.points_with_2_observations = 200;
    ref_.points_with_3_observations = 50;
  }
  // Frame `index`, 40 inliers (c2 holds: < 0.9 * 50, > 15) or 48 (c2 fails), in a map of `kfs` keyframes.
  KeyFrameChoice Decide(const KeyFrameInserter& k, std::int64_t index, int inliers, std::optional<double> alpha,
                        bool idle = true, int kfs = 3, std::int64_t recovery = TrackingStateMachine::kNoRecovery) {
    TrackedFrame f;
    f.index = index;
    return k.Decide(f, ref_, kfs, inliers, idle, alpha, recovery);
  }
  map::SnapshotKeyFrame ref_;
};

TEST_F(InserterWithEntropy, OffIsORBSLAMsRulesWhateverAlphaIs) {
  KeyFrameInserter k(KeyFrameDecisionOptions{}, Mode(EntropyMode::kOff));
  k.KeyFrameMade(100, 7, SE3d());
  EXPECT_EQ(Decide(k, 101, 40, 1.0).verdict, kInsert);
  EXPECT_EQ(Decide(k, 101, 48, 0.1).verdict, kNo);
  EXPECT_EQ(Decide(k, 120, 40, 1.0, /*idle=*/false).verdict, kBusy);
}

TEST_F(InserterWithEntropy, VetoAndTriggerActOnTheVerdictOfORBSLAMsRules) {
  KeyFrameInserter veto(KeyFrameDecisionOptions{}, Mode(EntropyMode::kVeto));
  veto.KeyFrameMade(100, 7, SE3d());
  KeyFrameChoice c = Decide(veto, 101, 40, 1.0);
  EXPECT_EQ(c.verdict, kNo);
  EXPECT_EQ(c.entropy, EntropyEffect::kVetoed);
  EXPECT_EQ(Decide(veto, 105, 40, 0.714162022).verdict, kInsert);

  KeyFrameInserter trigger(KeyFrameDecisionOptions{}, Mode(EntropyMode::kTrigger));
  trigger.KeyFrameMade(100, 7, SE3d());
  c = Decide(trigger, 105, 48, 0.714162022);  // c2 fails: ORB-SLAM says no
  EXPECT_EQ(c.verdict, kInsert);
  EXPECT_EQ(c.entropy, EntropyEffect::kTriggered);
  // Not while mapping is busy, nor in the 20 frames after a recovery in a map of more than 20 keyframes.
  EXPECT_EQ(Decide(trigger, 105, 48, 0.714162022, /*idle=*/false).verdict, kNo);
  EXPECT_EQ(Decide(trigger, 105, 48, 0.714162022, true, /*kfs=*/30, /*recovery=*/90).verdict, kNo);
  EXPECT_EQ(Decide(trigger, 110, 48, 0.714162022, true, /*kfs=*/30, /*recovery=*/90).verdict, kInsert);
  EXPECT_EQ(Decide(trigger, 105, 48, 0.714162022, true, /*kfs=*/20, /*recovery=*/90).verdict, kInsert);
}

TEST_F(InserterWithEntropy, ObserveEntropyFollowsKeyFramesAndTheMapReset) {
  KeyFrameInserter k(KeyFrameDecisionOptions{}, Mode(EntropyMode::kVeto));
  k.KeyFrameMade(100, 7, SE3d());
  EXPECT_EQ(*k.ObserveEntropy(101, Solve(-80)).alpha, 1.0);
  EXPECT_NEAR(*k.ObserveEntropy(102, Solve(-74)).alpha, 0.904720674, kTol);
  k.MapReset();
  EXPECT_EQ(k.reference(), map::kNoId);
  EXPECT_FALSE(k.ObserveEntropy(103, Solve(-74)).alpha.has_value());
}

}  // namespace
}  // namespace attslam::tracking
