// KeyFrameDecision: ORB-SLAM's monocular NeedNewKeyFrame, clause by clause (c1a, c1b, c2, the recovery rule, the
// 2-observation reference count of a young map) at both sides of every boundary, and option validation.
#include "runtime/tracking/keyframe_decision.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace attslam::tracking {
namespace {

// Options whose thresholds are exact in binary: ratio 0.5, so inliers < 0.5 * ref is an integer comparison.
KeyFrameDecisionOptions Options(int min_frames = 0, int max_frames = 20) {
  KeyFrameDecisionOptions o;
  o.min_frames = min_frames;
  o.max_frames = max_frames;
  o.ref_ratio = 0.5;
  o.min_inliers = 15;
  return o;
}

// A frame that passes every clause: 100 frames since the last keyframe, mapping idle, a mature map (5 keyframes,
// so the 3-observation count is the reference: 100), 30 inliers (< 50, > 15), no recent recovery.
KeyFrameInputs Passing() {
  KeyFrameInputs in;
  in.frame_index = 1000;
  in.last_keyframe_frame = 900;
  in.map_keyframes = 5;
  in.reference_points_2 = 400;
  in.reference_points_3 = 100;
  in.inliers = 30;
  in.mapping_idle = true;
  return in;
}

TEST(KeyFrameDecision, APassingFrameIsInsertedWhenMappingIsIdle) {
  const KeyFrameDecision d(Options());
  EXPECT_EQ(d.Decide(Passing()), KeyFrameVerdict::kInsert);
}

TEST(KeyFrameDecision, C1aMaxFramesSinceTheLastKeyFrameEvenWhenMappingIsBusy) {
  // Mapping busy: c1b is false, so only c1a can want a keyframe; a busy mapper turns the wish into a BA interrupt.
  const KeyFrameDecision d(Options(/*min_frames=*/0, /*max_frames=*/20));
  KeyFrameInputs in = Passing();
  in.mapping_idle = false;
  in.last_keyframe_frame = in.frame_index - 20;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kWantedButMappingBusy);
  in.last_keyframe_frame = in.frame_index - 19;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
}

TEST(KeyFrameDecision, C1bMinFramesSinceTheLastKeyFrameWithMappingIdle) {
  const KeyFrameDecision d(Options(/*min_frames=*/5, /*max_frames=*/20));
  KeyFrameInputs in = Passing();
  in.last_keyframe_frame = in.frame_index - 5;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  in.last_keyframe_frame = in.frame_index - 4;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  // ORB-SLAM's default min_frames = 0: the very next frame may become a keyframe when mapping is idle.
  const KeyFrameDecision orb(Options(/*min_frames=*/0, /*max_frames=*/20));
  in.last_keyframe_frame = in.frame_index - 1;
  EXPECT_EQ(orb.Decide(in), KeyFrameVerdict::kInsert);
  in.mapping_idle = false;
  EXPECT_EQ(orb.Decide(in), KeyFrameVerdict::kNo);  // neither c1a (1 < 20) nor c1b (busy)
}

TEST(KeyFrameDecision, NoKeyFrameWhileTheCameraNeitherMovesNorTurns) {
  KeyFrameDecisionOptions o = Options();
  o.still_baseline_ratio = 0.01;
  o.still_max_rotation_deg = 5.0;
  o.still_min_inliers = 20;  // Passing() has 30 inliers
  const KeyFrameDecision d(o);
  KeyFrameInputs in = Passing();
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);  // motion unknown: the rule abstains
  in.motion = MotionSinceKeyFrame{0.005, 1.0};
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kStandingStill);
  EXPECT_FALSE(d.MayInsert(in));  // nor may the entropy criterion add one
  in.motion = MotionSinceKeyFrame{0.01, 1.0};  // moved 1 % of the median depth: not standing still
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  EXPECT_TRUE(d.MayInsert(in));
  in.motion = MotionSinceKeyFrame{0.0, 5.0};  // turned 5 degrees on the spot
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  // Weak tracking: below still_min_inliers a keyframe is made even standing still.
  in.motion = MotionSinceKeyFrame{0.0, 0.0};
  in.inliers = 19;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  // A busy mapper is not interrupted for a keyframe the rule refuses.
  in.inliers = 30;
  in.mapping_idle = false;
  in.last_keyframe_frame = in.frame_index - 20;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kStandingStill);
  // ORB-SLAM's rules first: nothing wanted, nothing refused.
  in.mapping_idle = true;
  in.inliers = 60;  // c2 fails (not below 0.5 * 100)
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  // Off (ratio 0): ORB-SLAM's verdict.
  o.still_baseline_ratio = 0;
  in.inliers = 30;
  EXPECT_EQ(KeyFrameDecision(o).Decide(in), KeyFrameVerdict::kInsert);
}

TEST(KeyFrameDecision, C2TrackingWeakerThanTheReferenceButNotLost) {
  const KeyFrameDecision d(Options());
  KeyFrameInputs in = Passing();  // reference: 100 points with >= 3 observers, ratio 0.5
  in.inliers = 49;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  in.inliers = 50;  // not below 0.5 * 100
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  in.inliers = 16;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  in.inliers = 15;  // must be more than min_inliers
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  in.inliers = 0;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  // c2 failing vetoes c1a too, busy or idle.
  in.inliers = 80;
  in.last_keyframe_frame = in.frame_index - 1000;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  in.mapping_idle = false;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
}

TEST(KeyFrameDecision, C2UsesTheMonocularDefaultRatio) {
  KeyFrameDecisionOptions o;
  EXPECT_EQ(o.ref_ratio, 0.9);
  EXPECT_EQ(o.min_frames, 0);
  EXPECT_EQ(o.max_frames, 20);
  EXPECT_EQ(o.min_inliers, 15);
  const KeyFrameDecision d(o);
  KeyFrameInputs in = Passing();
  in.inliers = 89;  // < 0.9 * 100
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  in.inliers = 91;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
}

TEST(KeyFrameDecision, AMapOfAtMostTwoKeyFramesCountsPointsSeenTwice) {
  const KeyFrameDecision d(Options());
  KeyFrameInputs in = Passing();
  in.reference_points_2 = 100;
  in.reference_points_3 = 40;
  in.inliers = 30;  // < 0.5 * 100, but not < 0.5 * 40
  for (const int kfs : {1, 2}) {
    in.map_keyframes = kfs;
    EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert) << kfs << " keyframes";
  }
  for (const int kfs : {3, 4, 50}) {
    in.map_keyframes = kfs;
    EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo) << kfs << " keyframes";
  }
  // And the other way round: the 3-observation count alone decides once the map has 3 keyframes.
  in.reference_points_2 = 40;
  in.reference_points_3 = 100;
  in.map_keyframes = 2;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  in.map_keyframes = 3;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
}

TEST(KeyFrameDecision, NoKeyFrameRightAfterARecoveryInABigMap) {
  const KeyFrameDecision d(Options(/*min_frames=*/0, /*max_frames=*/20));
  KeyFrameInputs in = Passing();
  in.map_keyframes = 21;  // more than max_frames
  in.last_recovery_frame = in.frame_index - 19;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  in.mapping_idle = false;
  in.last_keyframe_frame = in.frame_index - 500;  // c1a would fire
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  in.mapping_idle = true;
  in.last_recovery_frame = in.frame_index - 20;  // max_frames frames later: allowed again
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  // A map of exactly max_frames keyframes is small: the rule does not apply.
  in.last_recovery_frame = in.frame_index - 1;
  in.map_keyframes = 20;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
  in.last_recovery_frame = in.frame_index;  // the recovery frame itself
  in.map_keyframes = 21;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  // The default (no recovery yet) never blocks.
  in.last_recovery_frame = KeyFrameInputs{}.last_recovery_frame;
  in.frame_index = 0;
  in.last_keyframe_frame = -20;
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kInsert);
}

TEST(KeyFrameDecision, BusyMappingTurnsEveryWantedKeyFrameIntoAnInterrupt) {
  const KeyFrameDecision d(Options(/*min_frames=*/0, /*max_frames=*/3));
  KeyFrameInputs in = Passing();
  in.mapping_idle = false;
  for (std::int64_t since = 0; since < 8; ++since) {
    in.last_keyframe_frame = in.frame_index - since;
    EXPECT_EQ(d.Decide(in), since >= 3 ? KeyFrameVerdict::kWantedButMappingBusy : KeyFrameVerdict::kNo)
        << since << " frames since the last keyframe";
  }
}

// The preconditions of a keyframe the entropy criterion adds: mapping accepts it, and the recovery window (the same
// boundaries as Decide's) is over; the ORB-SLAM clauses c1 and c2 play no part.
TEST(KeyFrameDecision, MayInsertIsMappingIdleOutsideTheRecoveryWindow) {
  const KeyFrameDecision d(Options(/*min_frames=*/0, /*max_frames=*/20));
  KeyFrameInputs in = Passing();
  in.inliers = 80;  // c2 fails: Decide says no, MayInsert does not care
  EXPECT_EQ(d.Decide(in), KeyFrameVerdict::kNo);
  EXPECT_TRUE(d.MayInsert(in));
  in.mapping_idle = false;
  EXPECT_FALSE(d.MayInsert(in));
  in.mapping_idle = true;
  in.map_keyframes = 21;
  in.last_recovery_frame = in.frame_index - 19;
  EXPECT_FALSE(d.MayInsert(in));
  in.last_recovery_frame = in.frame_index - 20;
  EXPECT_TRUE(d.MayInsert(in));
  in.last_recovery_frame = in.frame_index - 1;
  in.map_keyframes = 20;  // a small map: no window
  EXPECT_TRUE(d.MayInsert(in));
}

// ---------------------------------------------------------------------------------------------------------------
// Validate

TEST(KeyFrameDecisionOptions, DefaultsAndEdgesAreValid) {
  EXPECT_TRUE(KeyFrameDecisionOptions{}.Validate().ok());
  KeyFrameDecisionOptions o;
  o.min_frames = 20;
  o.max_frames = 20;
  o.ref_ratio = 1.0;
  o.min_inliers = 0;
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().message();
}

// Every rejected value: InvalidArgument, and the message names the field and the value found (the project's
// error convention: what was expected vs what was found).
TEST(KeyFrameDecisionOptions, RejectsEachBadFieldNamingItAndTheValue) {
  struct Case {
    const char* field;
    std::string value;
    KeyFrameDecisionOptions options;
  };
  std::vector<Case> cases;
  auto add = [&](const char* field, const std::string& value, auto edit) {
    KeyFrameDecisionOptions o;
    edit(o);
    cases.push_back({field, value, o});
  };
  add("min_frames", "-1", [](KeyFrameDecisionOptions& o) { o.min_frames = -1; });
  add("max_frames", "0", [](KeyFrameDecisionOptions& o) { o.max_frames = 0; });
  add("max_frames", "4", [](KeyFrameDecisionOptions& o) {
    o.min_frames = 5;
    o.max_frames = 4;
  });
  add("ref_ratio", "0", [](KeyFrameDecisionOptions& o) { o.ref_ratio = 0.0; });
  add("ref_ratio", "1.5", [](KeyFrameDecisionOptions& o) { o.ref_ratio = 1.5; });
  add("ref_ratio", "nan", [](KeyFrameDecisionOptions& o) { o.ref_ratio = std::numeric_limits<double>::quiet_NaN(); });
  add("min_inliers", "-3", [](KeyFrameDecisionOptions& o) { o.min_inliers = -3; });
  add("still_baseline_ratio", "1", [](KeyFrameDecisionOptions& o) { o.still_baseline_ratio = 1.0; });
  add("still_baseline_ratio", "-0.1", [](KeyFrameDecisionOptions& o) { o.still_baseline_ratio = -0.1; });
  add("still_max_rotation_deg", "-1", [](KeyFrameDecisionOptions& o) { o.still_max_rotation_deg = -1; });
  add("still_min_inliers", "-1", [](KeyFrameDecisionOptions& o) { o.still_min_inliers = -1; });
  for (const Case& c : cases) {
    const Status s = c.options.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.field << " = " << c.value;
    EXPECT_NE(s.message().find(c.field), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(c.value), std::string::npos)
        << "the message does not say what was found: " << s.message();
  }
}

}  // namespace
}  // namespace attslam::tracking
