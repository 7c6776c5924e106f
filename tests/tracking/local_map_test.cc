// LocalMap on a hand-built snapshot: keyframe voting and neighbours (order, the 10-neighbour and 80-keyframe
// caps), each frustum test of ProjectPoints with its hand-computed window, and the visible / found counters up to
// the keyframe message.
#include "runtime/tracking/local_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>
#include <vector>

#include "tests/tracking/tracking_test_util.h"

namespace attslam::tracking {
namespace {

using namespace test_util;  // NOLINT(build/namespaces)

Eigen::Vector3d PointAt(double u, double v, double z) { return {(u - kCx) / kFx * z, (v - kCy) / kFy * z, z}; }

// A frame at the origin with `n` keypoints, keypoint k matched to point slot matches[k] (-1: none).
TrackedFrame FrameMatching(const std::vector<int>& matches) {
  TrackedFrame f;
  for (std::size_t k = 0; k < matches.size(); ++k) AddKeypoint(&f, {10.0 + 20.0 * k, 10.0}, Descriptor{});
  Finish(&f);
  for (std::size_t k = 0; k < matches.size(); ++k) f.point_slot[k] = matches[k];
  return f;
}

std::vector<int> Slots(std::span<const int> s) { return {s.begin(), s.end()}; }

// The scene of most tests below (camera at the origin, identity rotation):
//   keyframes K0..K5 (slots 0..5); the frame matches P0 (seen by K0, K1), P1 (K1), P2 (K1, K2)
//   votes K1 = 3, K0 = 1, K2 = 1  ->  [K1, K0, K2], best K1; neighbours: K1 -> (K2, K3, K0) adds K3,
//   K0 -> (K4) adds K4, K2 -> none; K3's neighbour K5 is not reached (K3 was not voted for)
//   unmatched points: P3 (K1, K0: in the frustum), P4 (K0: behind), P5 (K2: outside the image), P6 (K2: too
//   close), P7 (K2: too far), P8 (K3: seen 90 degrees off its normal), P9 (K3: 45 degrees off, in), P10 (K4: in),
//   P11 (K5: not local)
struct Scene {
  std::shared_ptr<const map::LocalMapSnapshot> snap;
  double d3 = 0, d9 = 0, d10 = 0;  // distances of the in-frustum points
};

Scene MakeScene() {
  Scene s;
  SnapshotBuilder b(/*map_id=*/2);
  for (int k = 0; k < 6; ++k) b.AddKeyFrame(10 + k, SE3d());
  auto point = [&](int id, const Eigen::Vector3d& p, const Eigen::Vector3d& normal, double min_d, double max_d) {
    return b.AddPoint(id, p, Descriptor{}, normal, min_d, max_d);
  };
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 3; ++i) point(i, PointAt(100 + 50 * i, 100, 5), z, 0.1, 100);  // P0..P2
  const Eigen::Vector3d p3 = PointAt(400, 300, 5);
  s.d3 = p3.norm();
  point(3, p3, p3.normalized(), s.d3 * 1.3 / std::pow(1.2, 7), s.d3 * 1.3);  // level ceil(log 1.3 / log 1.2) = 2
  point(4, Eigen::Vector3d(0, 0, -5), -z, 0.1, 100);                           // behind
  point(5, PointAt(800, 100, 5), z, 0.1, 100);                                 // u = 800 > 752
  const Eigen::Vector3d p6 = PointAt(300, 200, 5);
  point(6, p6, p6.normalized(), p6.norm() / 0.7, 100);  // d < 0.8 min_distance = 1.14 d
  const Eigen::Vector3d p7 = PointAt(350, 200, 5);
  point(7, p7, p7.normalized(), 0.1, p7.norm() / 1.3);  // d > 1.2 max_distance = 0.92 d
  const Eigen::Vector3d p8 = PointAt(367, 100, 5);
  point(8, p8, p8.normalized().cross(Eigen::Vector3d::UnitX()).normalized(), 0.1, 100);  // cos = 0
  const Eigen::Vector3d p9 = PointAt(200, 150, 4);
  s.d9 = p9.norm();
  // Normal 45 degrees off the ray, turned about an axis perpendicular to it: cos = 0.7071.
  const Eigen::Vector3d axis9 = p9.normalized().cross(Eigen::Vector3d::UnitX()).normalized();
  point(9, p9, Eigen::AngleAxisd(std::numbers::pi / 4, axis9) * p9.normalized(), s.d9 / 10, s.d9);  // level 0
  const Eigen::Vector3d p10 = PointAt(600, 400, 6);
  s.d10 = p10.norm();
  point(10, p10, p10.normalized(), 0.1, 2 * s.d10);  // level ceil(log 2 / log 1.2) = ceil(3.80) = 4
  point(11, PointAt(500, 200, 5), z, 0.1, 100);
  b.Observe(0, 0);
  b.Observe(1, 0);
  b.Observe(1, 1);
  b.Observe(1, 2);
  b.Observe(2, 2);
  b.Observe(1, 3);
  b.Observe(0, 3);
  b.Observe(0, 4);
  for (int p : {5, 6, 7}) b.Observe(2, p);
  b.Observe(3, 8);
  b.Observe(3, 9);
  b.Observe(4, 10);
  b.Observe(5, 11);
  b.keyframe(1).covisible = {2, 3, 0};
  b.keyframe(0).covisible = {4};
  b.keyframe(3).covisible = {5};
  s.snap = b.Build();
  return s;
}

TEST(LocalMapKeyFrames, VotedByMatchesThenTheirNeighbours) {
  const Scene s = MakeScene();
  LocalMap lm;
  lm.Reset(s.snap);
  const TrackedFrame f = FrameMatching({0, -1, 1, 2});
  EXPECT_EQ(lm.SelectKeyFrames(f), 1);
  EXPECT_EQ(Slots(lm.keyframes()), (std::vector<int>{1, 0, 2, 3, 4}));
  // The matched points count as visible once; nothing else yet.
  for (int p = 0; p < 12; ++p) EXPECT_EQ(lm.visible(p), p <= 2 ? 1 : 0) << p;
  // Votes are zero again between frames: the same frame votes the same way.
  EXPECT_EQ(lm.SelectKeyFrames(f), 1);
  EXPECT_EQ(Slots(lm.keyframes()), (std::vector<int>{1, 0, 2, 3, 4}));
  EXPECT_EQ(lm.visible(0), 2);
}

TEST(LocalMapKeyFrames, TiesGoToTheLowerSlotAndNoObserverMeansNoLocalMap) {
  const Scene s = MakeScene();
  LocalMap lm;
  lm.Reset(s.snap);
  // Only P2: K1 and K2 one vote each -> K1 first (lower slot).
  EXPECT_EQ(lm.SelectKeyFrames(FrameMatching({2})), 1);
  EXPECT_EQ(Slots(lm.keyframes()), (std::vector<int>{1, 2, 3, 0}));  // K1's neighbours 3 and 0 after the voted
  // P11's only observer is K5; a point without observers gives no keyframe at all.
  EXPECT_EQ(lm.SelectKeyFrames(FrameMatching({11})), 5);
  SnapshotBuilder b;
  b.AddKeyFrame(1, SE3d());
  b.AddPoint(0, {0, 0, 5});
  LocalMap lonely;
  lonely.Reset(b.Build());
  EXPECT_EQ(lonely.SelectKeyFrames(FrameMatching({0})), -1);
  EXPECT_TRUE(lonely.keyframes().empty());
  EXPECT_EQ(lonely.SelectKeyFrames(FrameMatching({-1, -1})), -1);
}

TEST(LocalMapKeyFrames, AtMostTenNeighboursEachAndEightyInAll) {
  {
    // One voted keyframe with 15 covisible neighbours: 10 are taken.
    SnapshotBuilder b;
    for (int k = 0; k < 16; ++k) b.AddKeyFrame(k, SE3d());
    b.AddPoint(0, {0, 0, 5});
    b.Observe(0, 0);
    for (int k = 1; k < 16; ++k) b.keyframe(0).covisible.push_back(k);
    LocalMap lm;
    lm.Reset(b.Build());
    EXPECT_EQ(lm.SelectKeyFrames(FrameMatching({0})), 0);
    EXPECT_EQ(Slots(lm.keyframes()), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  }
  {
    // 75 voted keyframes (one matched point each), each with 3 fresh neighbours: the list stops at 80.
    SnapshotBuilder b;
    for (int k = 0; k < 75 + 225; ++k) b.AddKeyFrame(k, SE3d());
    std::vector<int> matches;
    for (int k = 0; k < 75; ++k) {
      b.AddPoint(k, {0, 0, 5});
      b.Observe(k, k);
      matches.push_back(k);
      b.keyframe(k).covisible = {75 + 3 * k, 76 + 3 * k, 77 + 3 * k};
    }
    LocalMap lm;
    lm.Reset(b.Build());
    lm.SelectKeyFrames(FrameMatching(matches));
    EXPECT_EQ(lm.keyframes().size(), LocalMap::kMaxKeyFrames);
    // The voted 75 (one vote each: slot order), then K0's 3 neighbours and 2 of K1's.
    std::vector<int> expected;
    for (int k = 0; k < 75; ++k) expected.push_back(k);
    for (int k : {75, 76, 77, 78, 79}) expected.push_back(k);
    EXPECT_EQ(Slots(lm.keyframes()), expected);
  }
  {
    // 90 voted keyframes are all kept (the cap applies to neighbours only, as in ORB-SLAM).
    SnapshotBuilder b;
    for (int k = 0; k < 91; ++k) b.AddKeyFrame(k, SE3d());
    std::vector<int> matches;
    for (int k = 0; k < 90; ++k) {
      b.AddPoint(k, {0, 0, 5});
      b.Observe(k, k);
      matches.push_back(k);
      b.keyframe(k).covisible = {90};
    }
    LocalMap lm;
    lm.Reset(b.Build());
    lm.SelectKeyFrames(FrameMatching(matches));
    EXPECT_EQ(lm.keyframes().size(), 90u);
  }
}

TEST(LocalMapPoints, FrustumScaleAndViewingAngleChecksWithTheirWindows) {
  const Scene s = MakeScene();
  LocalMap lm;
  lm.Reset(s.snap);
  const TrackedFrame f = FrameMatching({0, 1, 2});
  ASSERT_EQ(lm.SelectKeyFrames(f), 1);
  const frontend::ScalePyramid pyramid = TestPyramid();
  // P3..P10 are considered (P3 once although K1 and K0 both see it); P3, P9 and P10 pass.
  EXPECT_EQ(lm.ProjectPoints(f, TestProjector(), pyramid, /*after_recovery=*/false), 8);
  EXPECT_EQ(Slots(lm.ref_slots()), (std::vector<int>{3, 9, 10}));  // in local-keyframe order K1, K0, K2, K3, K4
  for (int p = 0; p < 12; ++p) EXPECT_EQ(lm.visible(p), (p <= 3 || p == 9 || p == 10) ? 1 : 0) << p;
  const auto refs = lm.refs();
  ASSERT_EQ(refs.size(), 3u);
  // P3: on its normal (cos 1 > 0.998): 2.5 px x 1.2^2 at level 2, levels 1..2, at its pixel.
  EXPECT_EQ(refs[0].predicted_level, 2);
  EXPECT_NEAR(refs[0].radius, 2.5 * 1.44, 1e-12);
  EXPECT_EQ(refs[0].min_level, 1);
  EXPECT_EQ(refs[0].max_level, 2);
  EXPECT_NEAR((refs[0].uv - Eigen::Vector2d(400, 300)).norm(), 0.0, 1e-9);
  EXPECT_EQ(refs[0].descriptor, s.snap->points[3].descriptor.data());
  EXPECT_LT(refs[0].angle, 0.0f);  // map points carry no angle: no orientation vote
  // P9: 45 degrees off its normal (cos 0.707 <= 0.998): 4 px at level 0 (d = max_distance), levels 0..0.
  EXPECT_EQ(refs[1].predicted_level, 0);
  EXPECT_NEAR(refs[1].radius, 4.0, 1e-12);
  EXPECT_EQ(refs[1].min_level, 0);
  EXPECT_EQ(refs[1].max_level, 0);
  EXPECT_NEAR((refs[1].uv - Eigen::Vector2d(200, 150)).norm(), 0.0, 1e-9);
  // P10: level 4, 2.5 x 1.2^4 px, levels 3..4.
  EXPECT_EQ(refs[2].predicted_level, 4);
  EXPECT_NEAR(refs[2].radius, 2.5 * std::pow(1.2, 4), 1e-12);
  EXPECT_EQ(refs[2].min_level, 3);
  EXPECT_EQ(refs[2].max_level, 4);
}

TEST(LocalMapPoints, ViewingAngleLimitsAndTheNarrowWindowOnTheNormal) {
  // One keyframe seeing five points at level 0 (d = max_distance), their normals turned away from the viewing ray
  // by 3, 4, 59, 61 and 90 degrees: cos 0.9986 (> 0.998: 2.5 px), 0.9976 (4 px), 0.515 (4 px), 0.485 and 0
  // (beyond 60 degrees: out).
  SnapshotBuilder b;
  const int kf = b.AddKeyFrame(1, SE3d());
  b.AddPoint(100, {0, 0, 5});  // matched: brings the keyframe in
  b.Observe(kf, 0);
  const std::vector<double> degrees = {3, 4, 59, 61, 90};
  for (std::size_t i = 0; i < degrees.size(); ++i) {
    const Eigen::Vector3d p = PointAt(150.0 + 100.0 * i, 300, 5);
    const Eigen::Vector3d axis = p.normalized().cross(Eigen::Vector3d::UnitY()).normalized();
    const Eigen::Vector3d normal = Eigen::AngleAxisd(degrees[i] * std::numbers::pi / 180, axis) * p.normalized();
    b.Observe(kf, b.AddPoint(static_cast<map::PointId>(i), p, Descriptor{}, normal, p.norm() / 10, p.norm()));
  }
  LocalMap lm;
  lm.Reset(b.Build());
  const TrackedFrame f = FrameMatching({0});
  ASSERT_EQ(lm.SelectKeyFrames(f), 0);
  EXPECT_EQ(lm.ProjectPoints(f, TestProjector(), TestPyramid(), false), 5);
  EXPECT_EQ(Slots(lm.ref_slots()), (std::vector<int>{1, 2, 3}));
  ASSERT_EQ(lm.refs().size(), 3u);
  EXPECT_EQ(lm.refs()[0].radius, 2.5);
  EXPECT_EQ(lm.refs()[1].radius, 4.0);
  EXPECT_EQ(lm.refs()[2].radius, 4.0);
}

TEST(LocalMapPoints, WindowsAreFiveTimesWiderRightAfterARecovery) {
  const Scene s = MakeScene();
  LocalMap lm;
  lm.Reset(s.snap);
  const TrackedFrame f = FrameMatching({0, 1, 2});
  lm.SelectKeyFrames(f);
  lm.ProjectPoints(f, TestProjector(), TestPyramid(), /*after_recovery=*/true);
  ASSERT_EQ(lm.refs().size(), 3u);
  EXPECT_NEAR(lm.refs()[0].radius, 5 * 2.5 * 1.44, 1e-12);
  EXPECT_NEAR(lm.refs()[1].radius, 5 * 4.0, 1e-12);
  EXPECT_NEAR(lm.refs()[2].radius, 5 * 2.5 * std::pow(1.2, 4), 1e-12);
}

TEST(LocalMapPoints, APointMovingAwayPredictsALowerLevel) {
  // The same point seen from farther: from 2 m behind the origin P10 is at d' = 8.79 instead of d = 7.02, and
  // its predicted level drops from 4 to ceil(log(2 d / d') / log 1.2) = ceil(2.57) = 3.
  const Scene s = MakeScene();
  LocalMap lm;
  lm.Reset(s.snap);
  TrackedFrame f = FrameMatching({0, 1, 2});
  f.T_c_w = PoseWithCentre({0, 0, -2});
  lm.SelectKeyFrames(f);
  lm.ProjectPoints(f, TestProjector(), TestPyramid(), false);
  const std::vector<int> slots = Slots(lm.ref_slots());
  const auto it = std::find(slots.begin(), slots.end(), 10);
  ASSERT_NE(it, slots.end());
  const double d = (s.snap->points[10].p_w - Eigen::Vector3d(0, 0, -2)).norm();
  const int expected = static_cast<int>(std::ceil(std::log(2 * s.d10 / d) / std::log(1.2)));
  EXPECT_EQ(expected, 3);
  EXPECT_EQ(lm.refs()[it - slots.begin()].predicted_level, expected);
}

TEST(LocalMapCounters, FoundVisibleAndTheirHandOverToAKeyFrame) {
  const Scene s = MakeScene();
  LocalMap lm;
  lm.Reset(s.snap);
  TrackedFrame f = FrameMatching({0, 1, 2, -1});
  // Frame 1: select + project, then the pose keeps P0, P2 and the newly matched P9.
  lm.SelectKeyFrames(f);
  lm.ProjectPoints(f, TestProjector(), TestPyramid(), false);
  f.point_slot = {0, -1, 2, 9};
  lm.CountFound(f);
  // Frame 2 (the same matches as frame 1 started with).
  TrackedFrame g = FrameMatching({0, 1, 2});
  lm.SelectKeyFrames(g);
  lm.ProjectPoints(g, TestProjector(), TestPyramid(), false);
  lm.CountFound(g);
  std::vector<map::PointVisibility> v;
  lm.TakeVisibility(&v);
  // visible: P0..P2 matched in both frames (2), P3, P9, P10 in the frustum in both (2);
  // found:   P0, P2 twice, P1 once (frame 2), P9 once (frame 1).
  const std::vector<std::tuple<map::PointId, int, int>> expected = {
      {0, 2, 2}, {1, 2, 1}, {2, 2, 2}, {3, 2, 0}, {9, 2, 1}, {10, 2, 0}};
  ASSERT_EQ(v.size(), expected.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(std::make_tuple(v[i].id, v[i].visible, v[i].found), expected[i]) << i;
  }
  // Handed over: zero again.
  for (int p = 0; p < 12; ++p) EXPECT_EQ(lm.visible(p) + lm.found(p), 0) << p;
  std::vector<map::PointVisibility> none;
  lm.TakeVisibility(&none);
  EXPECT_TRUE(none.empty());
}

TEST(LocalMapCounters, ANewSnapshotStartsTheCountsOver) {
  const Scene s = MakeScene();
  LocalMap lm;
  EXPECT_EQ(lm.snapshot(), nullptr);
  lm.Reset(s.snap);
  lm.SelectKeyFrames(FrameMatching({0, 1}));
  EXPECT_EQ(lm.visible(0), 1);
  // Refresh with a taker that has nothing new: the counts stay.
  EXPECT_FALSE(lm.Refresh([](std::shared_ptr<const map::LocalMapSnapshot>*) { return false; }));
  EXPECT_EQ(lm.visible(0), 1);
  // A new snapshot (here the same contents, version 2): counts sized to it and zero.
  auto next = std::make_shared<map::LocalMapSnapshot>(*s.snap);
  next->version = 2;
  EXPECT_TRUE(lm.Refresh([&](std::shared_ptr<const map::LocalMapSnapshot>* current) {
    *current = next;
    return true;
  }));
  EXPECT_EQ(lm.snapshot()->version, 2u);
  EXPECT_EQ(lm.visible(0), 0);
}

}  // namespace
}  // namespace attslam::tracking
