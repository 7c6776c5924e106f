// Keyframe culling, ORB-SLAM's KeyFrameCulling: which points count as redundant (more than 3 views, 3 other
// keyframes at level <= level + 1), the strict 90 % rule, and the keyframes that are never culled.
#include "runtime/mapping/keyframe_culling.h"

#include <gtest/gtest.h>

#include <vector>

#include "tests/map/map_test_util.h"

namespace attslam::mapping {
namespace {

using map::KeyFrame;
using map::MapPoint;

// Keyframes with 64 keypoints, keypoint i at level levels[i] (0 unless given).
class CullingTest : public ::testing::Test {
 protected:
  KeyFrame* Add(map::KeyFrameId id, const std::vector<int>& levels = {}) {
    return map_.AddKeyFrame(map::test_util::MakeData(id, 64, levels), map::test_util::PoseWithCentre({id * 0.1, 0, 0}));
  }
  // A point seen by kfs[v] at keypoint keypoints[v].
  MapPoint* Point(const std::vector<KeyFrame*>& kfs, const std::vector<int>& keypoints) {
    MapPoint* p = map_.AddPoint({0, 0, 5}, kfs.front());
    for (std::size_t v = 0; v < kfs.size(); ++v) map::Map::AddObservation(p, kfs[v], keypoints[v]);
    return p;
  }
  map::Map map_{1};
};

TEST_F(CullingTest, ARedundantPointHasThreeOtherViewsAtTheSameOrTheNextCoarserLevel) {
  KeyFrame* c = Add(1, {2, 2, 2, 2, 2});  // the candidate: its keypoints 0 .. 4 at level 2
  // The others' keypoints 0 .. 5 at levels 3 (= 2 + 1: counts), 4 (too coarse), 0 (finer: counts), 3, 4, 0.
  const std::vector<int> levels = {3, 4, 0, 3, 4, 0};
  KeyFrame* a = Add(2, levels);
  KeyFrame* b = Add(3, levels);
  KeyFrame* d = Add(4, levels);
  KeyFrame* e = Add(5, levels);
  Point({c, a, b, d}, {0, 0, 0, 0});        // others at 3, 3, 3: redundant
  Point({c, a, b, d}, {1, 1, 1, 2});        // others at 4, 4, 0: one counts, not redundant
  Point({c, a, b}, {2, 2, 2});              // 3 views in all (ORB-SLAM needs more than 3): not redundant
  Point({c, a, b, d, e}, {3, 4, 5, 3, 0});  // others at 4, 0, 3, 3: three count, redundant
  MapPoint* bad = Point({c, a, b, d}, {4, 3, 3, 4});
  bad->bad = true;  // not counted at all
  const Redundancy r = CountRedundantPoints(*c);
  EXPECT_EQ(r.points, 4);
  EXPECT_EQ(r.redundant, 2);
}

TEST_F(CullingTest, MoreThanNinetyPercentRedundantIsCulledExactlyNinetyIsNot) {
  // kf the new keyframe, k1 the gauge. c9: 18 points seen by k1, kf, k3 too (redundant) and 2 seen by k1 only:
  // 18 > 0.9 * 20 is false, kept. c10: 20 points seen by k1, kf, k3: culled. k3 also has 20 points of its own
  // (seen by k1 only), so it is not redundant itself: 38 of 58.
  KeyFrame* k1 = Add(1);
  KeyFrame* kf = Add(2);
  KeyFrame* k3 = Add(3);
  KeyFrame* c9 = Add(4);
  KeyFrame* c10 = Add(5);
  for (int i = 0; i < 18; ++i) Point({c9, k1, kf, k3}, {i, i, i, i});
  for (int i = 18; i < 20; ++i) Point({c9, k1}, {i, i});
  for (int i = 0; i < 20; ++i) Point({c10, k1, kf, k3}, {i, 20 + i, 20 + i, 20 + i});
  for (int i = 0; i < 20; ++i) Point({k3, k1}, {40 + i, 40 + i});
  for (const auto& k : map_.keyframes()) map::Map::UpdateConnections(k.get());
  ASSERT_EQ(map::test_util::OrderedById(kf),
            (std::vector<std::pair<map::KeyFrameId, int>>{{1, 38}, {3, 38}, {5, 20}, {4, 18}}));
  EXPECT_EQ(CountRedundantPoints(*c9).points, 20);
  EXPECT_EQ(CountRedundantPoints(*c9).redundant, 18);
  EXPECT_EQ(CountRedundantPoints(*k3).redundant, 38);

  EXPECT_EQ(CullRedundantKeyFrames(kf, 0.9, &map_), 1);
  EXPECT_FALSE(k3->bad);
  EXPECT_TRUE(c10->bad);
  EXPECT_FALSE(c9->bad);
  EXPECT_EQ(map_.NumGoodKeyFrames(), 4);
  // c10's points lost that view and kept the other three.
  EXPECT_EQ(k1->points[20]->observations.size(), 3u);
  EXPECT_EQ(kf->connections.count(c10), 0u);
}

TEST_F(CullingTest, TheGaugeAndTheNewKeyFrameAreNeverCulledAndEachCullSeesTheLast) {
  // Five keyframes share 20 points: every point has 5 views, so every keyframe is 100 % redundant at first.
  // kf's candidates by id (all weight 20): k1 is the gauge (skipped), a is culled (its points keep 4 views),
  // b is culled (others k1, kf, c: still 3), then c's points have 3 views, not more than 3: c stays.
  KeyFrame* k1 = Add(1);
  KeyFrame* kf = Add(2);
  KeyFrame* a = Add(3);
  KeyFrame* b = Add(4);
  KeyFrame* c = Add(5);
  for (int i = 0; i < 20; ++i) Point({k1, kf, a, b, c}, {i, i, i, i, i});
  for (const auto& k : map_.keyframes()) map::Map::UpdateConnections(k.get());
  EXPECT_EQ(CountRedundantPoints(*k1).redundant, 20);
  EXPECT_EQ(CullRedundantKeyFrames(kf, 0.9, &map_), 2);
  EXPECT_FALSE(k1->bad);
  EXPECT_FALSE(kf->bad);
  EXPECT_TRUE(a->bad);
  EXPECT_TRUE(b->bad);
  EXPECT_FALSE(c->bad);
  EXPECT_EQ(map_.NumGoodPoints(), 20);
}

}  // namespace
}  // namespace attslam::mapping
