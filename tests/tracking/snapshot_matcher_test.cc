// SnapshotMatcher: the three projection searches on hand-placed keypoints. Points sit at depth 5 in front of a
// camera at the origin (identity pose), at chosen pixels; the frame's keypoints are put at known offsets from
// those pixels, so every window, level range, distance threshold and ratio test is decided by numbers written in
// the test.
#include "runtime/tracking/snapshot_matcher.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "tests/tracking/tracking_test_util.h"

namespace attslam::tracking {
namespace {

using namespace test_util;  // NOLINT(build/namespaces)

// The world point seen at pixel (u, v) at depth z by the camera at the origin.
Eigen::Vector3d PointAt(double u, double v, double z = 5.0) {
  return {(u - kCx) / kFx * z, (v - kCy) / kFy * z, z};
}

SnapshotMatcher MakeMatcher() {
  return SnapshotMatcher(kernels::orb::SelectHammingKernels(kernels::BestIsa()), TestProjector());
}

// A last frame matched to `n` points of a snapshot (slot i <-> keypoint i), the points at pixels `uv[i]`.
struct LastFrameScene {
  map::LocalMapSnapshot* snap = nullptr;
  std::shared_ptr<const map::LocalMapSnapshot> built;
  std::vector<Eigen::Vector2d> uv;
  std::vector<Descriptor> d;
  TrackedFrame last;
};

LastFrameScene MakeLastFrameScene(const std::vector<Eigen::Vector2d>& pixels, int last_level) {
  std::mt19937 rng(3);
  LastFrameScene s;
  SnapshotBuilder b;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    s.d.push_back(RandomDescriptor(rng));
    b.AddPoint(100 + static_cast<map::PointId>(i), PointAt(pixels[i].x(), pixels[i].y()), s.d.back());
    // The last frame's keypoints: where they were does not matter, only their level and angle.
    AddKeypoint(&s.last, Eigen::Vector2d(10.0 + i, 10.0), RandomDescriptor(rng), last_level, 30.0f);
  }
  Finish(&s.last);
  for (std::size_t i = 0; i < pixels.size(); ++i) s.last.point_slot[i] = static_cast<int>(i);
  s.uv = pixels;
  s.built = b.Build();
  return s;
}

// The current frame: keypoint k at uv[order[k]] + offset[order[k]], descriptor d[...] with `flips` bits flipped.
TrackedFrame CurrentFrame(const LastFrameScene& s, const std::vector<int>& order, const std::vector<double>& offset_x,
                          int level, int flips = 10) {
  std::mt19937 rng(11);
  TrackedFrame f;
  for (int i : order) {
    AddKeypoint(&f, s.uv[i] + Eigen::Vector2d(offset_x[i], 0.0), FlipBits(s.d[i], flips, rng), level, 30.0f);
  }
  Finish(&f);
  f.T_c_w = SE3d();  // the guess: the camera at the origin, where the points project onto uv exactly
  return f;
}

std::vector<Eigen::Vector2d> Grid12() {  // 110 px apart: no window below 55 px reaches a neighbour
  std::vector<Eigen::Vector2d> uv;
  for (double y : {120.0, 260.0})
    for (double x : {100.0, 210.0, 320.0, 430.0, 540.0, 650.0}) uv.emplace_back(x, y);
  return uv;
}

std::vector<int> Reversed(int n) {
  std::vector<int> o;
  for (int i = n - 1; i >= 0; --i) o.push_back(i);
  return o;
}

// ---------------------------------------------------------------------------------------------------------------
// MatchLastFrame

TEST(MatchLastFrame, MatchesEachProjectedPointWithinTheWindowToItsKeypoint) {
  const LastFrameScene s = MakeLastFrameScene(Grid12(), /*last_level=*/0);
  TrackedFrame current = CurrentFrame(s, Reversed(12), std::vector<double>(12, 10.0), /*level=*/0);
  current.point_slot.assign(12, 5);  // stale matches: replaced
  SnapshotMatcher m = MakeMatcher();
  const int n = m.MatchLastFrame(s.last, *s.built, TestPyramid(), /*radius=*/15.0, /*min_matches=*/12, &current);
  EXPECT_EQ(n, 12);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(current.point_slot[k], 11 - k) << k;  // keypoints in reversed order
  EXPECT_EQ(current.NumMatches(), 12);
  // The pose guess is read, not changed.
  EXPECT_EQ(current.T_c_w.translation(), Eigen::Vector3d::Zero());
}

TEST(MatchLastFrame, TooFewMatchesDoubleTheWindowOnASecondAttempt) {
  // Keypoints 0..5 are 10 px off (inside 15), 6..11 are 20 px off (outside 15, inside 30).
  const LastFrameScene s = MakeLastFrameScene(Grid12(), 0);
  std::vector<double> offset(12, 10.0);
  for (int i = 6; i < 12; ++i) offset[i] = 20.0;
  std::vector<int> order(12);
  for (int i = 0; i < 12; ++i) order[i] = i;
  SnapshotMatcher m = MakeMatcher();
  {
    // 6 found in the first attempt = min_matches: no second attempt, the far ones stay unmatched.
    TrackedFrame current = CurrentFrame(s, order, offset, 0);
    EXPECT_EQ(m.MatchLastFrame(s.last, *s.built, TestPyramid(), 15.0, /*min_matches=*/6, &current), 6);
    for (int k = 0; k < 12; ++k) EXPECT_EQ(current.point_slot[k], k < 6 ? k : -1) << k;
  }
  {
    // 6 < 7: the second attempt with r = 30 finds all 12.
    TrackedFrame current = CurrentFrame(s, order, offset, 0);
    EXPECT_EQ(m.MatchLastFrame(s.last, *s.built, TestPyramid(), 15.0, /*min_matches=*/7, &current), 12);
    for (int k = 0; k < 12; ++k) EXPECT_EQ(current.point_slot[k], k) << k;
  }
  {
    // 35 px is outside both windows: nothing, and the count of the last attempt is returned.
    TrackedFrame current = CurrentFrame(s, order, std::vector<double>(12, 35.0), 0);
    EXPECT_EQ(m.MatchLastFrame(s.last, *s.built, TestPyramid(), 15.0, 7, &current), 0);
  }
}

TEST(MatchLastFrame, TheWindowScalesWithTheLastKeypointsLevelAndLevelsStayWithinOne) {
  // Last keypoints at level 2: r = 15 * 1.2^2 = 21.6 px, so 20 px off is found in the first attempt.
  const LastFrameScene s = MakeLastFrameScene(Grid12(), /*last_level=*/2);
  SnapshotMatcher m = MakeMatcher();
  for (const auto& [level, expected] : std::vector<std::pair<int, int>>{{0, 0}, {1, 12}, {2, 12}, {3, 12}, {4, 0}}) {
    TrackedFrame current = CurrentFrame(s, Reversed(12), std::vector<double>(12, 20.0), level);
    EXPECT_EQ(m.MatchLastFrame(s.last, *s.built, TestPyramid(), 15.0, /*min_matches=*/1, &current), expected)
        << "current level " << level;
  }
  // 23 px is beyond 21.6: found only by the second attempt (43.2 px).
  TrackedFrame current = CurrentFrame(s, Reversed(12), std::vector<double>(12, 23.0), 2);
  EXPECT_EQ(m.MatchLastFrame(s.last, *s.built, TestPyramid(), 15.0, 1, &current), 12);
}

TEST(MatchLastFrame, OnlyInlierMatchesOfTheLastFrameInFrontOfTheCameraWithinTheDescriptorThreshold) {
  LastFrameScene s = MakeLastFrameScene(Grid12(), 0);
  s.last.outlier[0] = 1;     // an outlier of the last pose: not searched
  s.last.point_slot[1] = -1;  // unmatched
  // Point 2 moves behind the camera (its keypoint stays where it would have been).
  const_cast<map::LocalMapSnapshot&>(*s.built).points[2].p_w.z() = -5.0;
  SnapshotMatcher m = MakeMatcher();
  {
    TrackedFrame current = CurrentFrame(s, Reversed(12), std::vector<double>(12, 5.0), 0, /*flips=*/100);
    EXPECT_EQ(m.MatchLastFrame(s.last, *s.built, TestPyramid(), 15.0, 1, &current), 9);  // 12 - 3
    for (int slot : {0, 1, 2}) EXPECT_EQ(current.point_slot[11 - slot], -1) << slot;
  }
  {
    // 101 bits differ: beyond TH_HIGH = 100.
    TrackedFrame current = CurrentFrame(s, Reversed(12), std::vector<double>(12, 5.0), 0, /*flips=*/101);
    EXPECT_EQ(m.MatchLastFrame(s.last, *s.built, TestPyramid(), 15.0, 1, &current), 0);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// MatchKeyFrame

struct KeyFrameScene {
  std::shared_ptr<const map::LocalMapSnapshot> snap;
  std::vector<Eigen::Vector2d> uv;
  std::vector<Descriptor> kf_d;  // the keyframe's keypoint descriptors (the search compares these)
};

// Points at 150 px spacing, each observed by keyframe keypoint i (level 1) with its own descriptor, while the
// points' own descriptors are unrelated random ones.
KeyFrameScene MakeKeyFrameScene() {
  std::mt19937 rng(5);
  KeyFrameScene s;
  SnapshotBuilder b;
  frontend::FrameFeatures kf_features;
  for (double y : {100.0, 250.0, 400.0})
    for (double x : {100.0, 250.0, 400.0, 550.0}) s.uv.emplace_back(x, y);
  for (std::size_t i = 0; i < s.uv.size(); ++i) {
    b.AddPoint(static_cast<map::PointId>(i), PointAt(s.uv[i].x(), s.uv[i].y()), RandomDescriptor(rng));
    s.kf_d.push_back(RandomDescriptor(rng));
    matching::test_frames::AddKeypoint(&kf_features, Eigen::Vector2d(5.0 * i, 5.0), /*level=*/1, 45.0f, s.kf_d[i]);
  }
  const int kf = b.AddKeyFrame(7, SE3d(), kf_features);
  for (std::size_t i = 0; i < s.uv.size(); ++i) b.Observe(kf, static_cast<int>(i), static_cast<int>(i));
  s.snap = b.Build();
  return s;
}

TEST(MatchKeyFrame, MatchesTheKeyFramesKeypointDescriptorsInAFixedWindow) {
  const KeyFrameScene s = MakeKeyFrameScene();
  std::mt19937 rng(2);
  SnapshotMatcher m = MakeMatcher();
  // 40 px off, level 3 (keyframe level 1 + 2), 20 bits from the keyframe's descriptor: inside a 60 px window.
  TrackedFrame current;
  for (std::size_t i = 0; i < s.uv.size(); ++i) {
    AddKeypoint(&current, s.uv[i] + Eigen::Vector2d(0.0, 40.0), FlipBits(s.kf_d[i], 20, rng), 3, 45.0f);
  }
  Finish(&current);
  EXPECT_EQ(m.MatchKeyFrame(s.snap->keyframes[0], *s.snap, /*radius=*/60.0, &current), 12);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(current.point_slot[k], k);
  // A 39 px window no longer reaches them.
  EXPECT_EQ(m.MatchKeyFrame(s.snap->keyframes[0], *s.snap, 39.0, &current), 0);
  EXPECT_EQ(current.NumMatches(), 0);  // the matches are replaced, not added to
}

TEST(MatchKeyFrame, LevelsWithinTwoAndDistanceAtMostFifty) {
  const KeyFrameScene s = MakeKeyFrameScene();
  std::mt19937 rng(2);
  SnapshotMatcher m = MakeMatcher();
  // keypoint i: level and flipped bits chosen per i; expected match or not.
  struct Case {
    int level, flips;
    bool match;
  };
  const std::vector<Case> cases = {{0, 10, true}, {3, 10, true}, {4, 10, false}, {1, 50, true},
                                   {1, 51, false}, {2, 0, true}, {1, 200, false}, {1, 30, true}};
  TrackedFrame current;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    AddKeypoint(&current, s.uv[i], FlipBits(s.kf_d[i], cases[i].flips, rng), cases[i].level, 45.0f);
  }
  Finish(&current);
  int expected = 0;
  for (const Case& c : cases) expected += c.match;
  EXPECT_EQ(m.MatchKeyFrame(s.snap->keyframes[0], *s.snap, 60.0, &current), expected);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(current.point_slot[i], cases[i].match ? static_cast<int>(i) : -1)
        << "level " << cases[i].level << ", " << cases[i].flips << " bits";
  }
}

TEST(MatchKeyFrame, RatioSevenTenthsBetweenTheTwoBestCandidates) {
  const KeyFrameScene s = MakeKeyFrameScene();
  std::mt19937 rng(4);
  SnapshotMatcher m = MakeMatcher();
  // Around point 0: candidates at 10 and 13 bits (10 < 0.7 * 13 = 9.1 fails); around point 1: 5 and 13 (passes).
  TrackedFrame current;
  AddKeypoint(&current, s.uv[0] + Eigen::Vector2d(3, 0), FlipBits(s.kf_d[0], 10, rng), 1, 45.0f);
  AddKeypoint(&current, s.uv[0] + Eigen::Vector2d(-3, 0), FlipBits(s.kf_d[0], 13, rng), 1, 45.0f);
  const int good = AddKeypoint(&current, s.uv[1] + Eigen::Vector2d(3, 0), FlipBits(s.kf_d[1], 5, rng), 1, 45.0f);
  AddKeypoint(&current, s.uv[1] + Eigen::Vector2d(-3, 0), FlipBits(s.kf_d[1], 13, rng), 1, 45.0f);
  Finish(&current);
  EXPECT_EQ(m.MatchKeyFrame(s.snap->keyframes[0], *s.snap, 60.0, &current), 1);
  EXPECT_EQ(current.point_slot[good], 1);
  EXPECT_EQ(current.NumMatches(), 1);
}

// ---------------------------------------------------------------------------------------------------------------
// MatchMore

TEST(MatchMore, KeepsEarlierMatchesAndAppliesTheRatioOnlyAtTheSameLevel) {
  std::mt19937 rng(9);
  const Descriptor a = RandomDescriptor(rng), b = RandomDescriptor(rng), c = RandomDescriptor(rng);
  TrackedFrame current;
  // Keypoint 0: matched already (to slot 40) and the best candidate for ref 0.
  AddKeypoint(&current, {100, 100}, a, 0);
  const int second = AddKeypoint(&current, {104, 100}, FlipBits(a, 20, rng), 0);
  // Around ref 1: 10 and 12 bits at levels 1 and 2 (different levels: no ratio test).
  const int b1 = AddKeypoint(&current, {300, 200}, FlipBits(b, 10, rng), 1);
  AddKeypoint(&current, {303, 200}, FlipBits(b, 12, rng), 2);
  // Around ref 2: 10 and 12 bits both at level 1 (10 < 0.8 * 12 = 9.6 fails).
  AddKeypoint(&current, {500, 300}, FlipBits(c, 10, rng), 1);
  AddKeypoint(&current, {503, 300}, FlipBits(c, 12, rng), 1);
  Finish(&current);
  current.point_slot[0] = 40;

  std::vector<matching::ProjectedFeature> refs(3);
  const Descriptor* ds[3] = {&a, &b, &c};
  const Eigen::Vector2d uvs[3] = {{101, 100}, {301, 200}, {501, 300}};
  for (int r = 0; r < 3; ++r) {
    refs[r].uv = uvs[r];
    refs[r].radius = 8.0;
    refs[r].min_level = 0;
    refs[r].max_level = 2;
    refs[r].descriptor = ds[r]->data();
  }
  const std::vector<int> slots = {7, 8, 9};
  SnapshotMatcher m = MakeMatcher();
  EXPECT_EQ(m.MatchMore(refs, slots, &current), 2);
  EXPECT_EQ(current.point_slot[0], 40);       // kept
  EXPECT_EQ(current.point_slot[second], 7);   // ref 0 takes the next best
  EXPECT_EQ(current.point_slot[b1], 8);
  for (int k = 4; k < 6; ++k) EXPECT_EQ(current.point_slot[k], -1);
}

}  // namespace
}  // namespace attslam::tracking
