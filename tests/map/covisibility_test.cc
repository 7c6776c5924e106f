// Map::UpdateConnections, ORB-SLAM's covisibility graph: weights, the `ordered` rule (>= 15, or the single best)
// with deterministic ties, the reverse edges it writes into the neighbours, and random maps grown as mapping
// grows them, checked against counts from scratch.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "runtime/map/map_types.h"
#include "tests/map/map_test_util.h"

namespace attslam::map {
namespace {

using namespace attslam::map::test_util;  // NOLINT(build/namespaces)

// ---------------------------------------------------------------------------------------------------------------
// UpdateConnections

TEST(MapConnections, WeightsAreSharedPointsAndOrderedKeepsThoseReaching15) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  KeyFrame* k4 = m.AddKeyFrame(4);
  KeyFrame* k5 = m.AddKeyFrame(5);
  m.Share({k1, k2}, 30);
  m.Share({k1, k3}, 15);  // exactly the threshold: in
  m.Share({k1, k4}, 14);  // one below: out
  m.Share({k1, k5}, 15);  // same weight as k3: ascending id breaks the tie
  const std::vector<MapPoint*> bad = m.Share({k1, k4}, 40);
  for (MapPoint* p : bad) p->bad = true;  // bad points never count (set directly: their links stay)
  Map::UpdateConnections(k1);
  EXPECT_EQ(ConnectionsById(k1), (std::map<KeyFrameId, int>{{2, 30}, {3, 15}, {4, 14}, {5, 15}}));
  EXPECT_EQ(OrderedById(k1), (std::vector<std::pair<KeyFrameId, int>>{{2, 30}, {3, 15}, {5, 15}}));
  EXPECT_EQ(k1->BestCovisible(2), (std::vector<KeyFrame*>{k2, k3}));
  EXPECT_EQ(k1->BestCovisible(-1, 16), (std::vector<KeyFrame*>{k2}));
  EXPECT_EQ(k1->BestCovisible(0).size(), 0u);
  EXPECT_EQ(k1->BestCovisible(-1).size(), 3u);
}

TEST(MapConnections, BelowTheThresholdOnlyTheSingleBestIsOrderedWithTiesToTheLowestId) {
  for (const bool reversed : {false, true}) {
    MapBuilder m;
    KeyFrame* k1 = m.AddKeyFrame(1);
    std::vector<KeyFrame*> others;
    for (KeyFrameId id : {9, 4, 6, 2}) others.push_back(m.AddKeyFrame(id));
    if (reversed) std::reverse(others.begin(), others.end());
    for (KeyFrame* o : others) m.Share({k1, o}, o->id() == 2 ? 3 : 7);  // 9, 4 and 6 tie at 7
    Map::UpdateConnections(k1);
    EXPECT_EQ(OrderedById(k1), (std::vector<std::pair<KeyFrameId, int>>{{4, 7}})) << "reversed " << reversed;
  }
}

TEST(MapConnections, ReverseEdgesGetTheWeightAndTheNewKeyFrameWhenItReaches15) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  KeyFrame* k4 = m.AddKeyFrame(4);
  m.Share({k1, k2}, 40);
  m.Share({k1, k3}, 40);
  m.UpdateAllConnections();
  m.Share({k4, k1}, 20);
  m.Share({k4, k2}, 5);
  Map::UpdateConnections(k4);  // only the new keyframe, as mapping does
  EXPECT_EQ(k1->connections.at(k4), 20);
  EXPECT_EQ(k2->connections.at(k4), 5);
  EXPECT_EQ(OrderedById(k1), (std::vector<std::pair<KeyFrameId, int>>{{2, 40}, {3, 40}, {4, 20}}));
  EXPECT_EQ(OrderedById(k2), (std::vector<std::pair<KeyFrameId, int>>{{1, 40}}));  // 5 < 15: not ordered
  EXPECT_EQ(k3->connections.count(k4), 0u);
}

TEST(MapConnections, AStrongNewNeighbourReplacesTheWeakSingleBest) {
  // k2 has one weak edge (k1, 8): its single best. k3 arrives sharing 20 with k2: k2->ordered must now hold only
  // edges reaching 15, i.e. (k3, 20), and not the weak fallback any more.
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  m.Share({k1, k2}, 8);
  m.UpdateAllConnections();
  ASSERT_EQ(OrderedById(k2), (std::vector<std::pair<KeyFrameId, int>>{{1, 8}}));
  KeyFrame* k3 = m.AddKeyFrame(3);
  m.Share({k3, k2}, 20);
  Map::UpdateConnections(k3);
  EXPECT_EQ(OrderedById(k2), (std::vector<std::pair<KeyFrameId, int>>{{3, 20}}));
}

TEST(MapConnections, AWeakNewNeighbourThatBeatsTheSingleBestBecomesIt) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  m.Share({k1, k2}, 6);
  m.UpdateAllConnections();
  KeyFrame* k3 = m.AddKeyFrame(3);
  m.Share({k3, k2}, 12);
  Map::UpdateConnections(k3);
  EXPECT_EQ(OrderedById(k2), (std::vector<std::pair<KeyFrameId, int>>{{3, 12}}));
}

TEST(MapConnections, AWeakenedEdgeIsDroppedFromTheNeighboursOrderedInFavourOfItsBest) {
  // k2: (k1, 20) ordered, (k3, 8) not. Points of k1-k2 are culled down to 4: k2's single best becomes k3.
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  const std::vector<MapPoint*> shared = m.Share({k1, k2}, 20);
  m.Share({k2, k3}, 8);
  m.UpdateAllConnections();
  ASSERT_EQ(OrderedById(k2), (std::vector<std::pair<KeyFrameId, int>>{{1, 20}}));
  for (int i = 0; i < 16; ++i) m.map.ErasePoint(shared[i]);
  Map::UpdateConnections(k1);
  EXPECT_EQ(ConnectionsById(k2), (std::map<KeyFrameId, int>{{1, 4}, {3, 8}}));
  EXPECT_EQ(OrderedById(k2), (std::vector<std::pair<KeyFrameId, int>>{{3, 8}}));
}

TEST(MapConnections, AKeyFrameThatSharesNothingAnyMoreIsDroppedByItsNeighbours) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  const std::vector<MapPoint*> shared = m.Share({k1, k2}, 20);
  m.Share({k2, k3}, 5);
  m.UpdateAllConnections();
  for (MapPoint* p : shared) m.map.ErasePoint(p);
  Map::UpdateConnections(k1);
  EXPECT_TRUE(k1->connections.empty());
  EXPECT_TRUE(k1->ordered.empty());
  EXPECT_EQ(ConnectionsById(k2), (std::map<KeyFrameId, int>{{3, 5}}));
  EXPECT_EQ(OrderedById(k2), ExpectedOrdered(ConnectionsById(k2)))
      << "k2->ordered is " << Describe(OrderedById(k2)) << " but k2 still has connections";
}

// Random maps grown keyframe by keyframe as mapping does: the new keyframe re-observes some old points and creates
// new ones with an older keyframe, some points are culled, now and then a keyframe is culled, and UpdateConnections
// runs on the new keyframe only. After every step each good keyframe's edges must be symmetric and its `ordered`
// must follow the rule for its own connections (which may lag behind erased points until it is refreshed itself).
// After refreshing every keyframe the connections must equal the shared-point counts.
TEST(MapConnections, IncrementalUpdatesKeepEveryKeyFrameConsistent) {
  for (const unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    std::mt19937 rng(seed);
    MapBuilder m(2000);
    std::vector<MapPoint*> points;
    std::vector<KeyFrame*> kfs;
    int violations = 0;
    std::string first_violation;
    auto check_ordered = [&](const char* when) {
      for (KeyFrame* kf : kfs) {
        if (kf->bad) continue;
        const auto want = ExpectedOrdered(ConnectionsById(kf));
        bool ok = OrderedById(kf) == want;
        for (const auto& [other, w] : kf->connections) ok = ok && !other->bad && other->connections.count(kf) == 1;
        if (ok) continue;
        if (violations++ == 0) {
          first_violation = std::string(when) + ": keyframe " + std::to_string(kf->id()) + " ordered " +
                            Describe(OrderedById(kf)) + ", expected " + Describe(want);
        }
      }
    };
    for (KeyFrameId id = 1; id <= 16; ++id) {
      KeyFrame* kf = m.AddKeyFrame(id);
      for (MapPoint* p : points) {
        if (!p->bad && p->ObservationIndex(kf) < 0 && rng() % 4 == 0) Map::AddObservation(p, kf, m.NextKeypoint(kf));
      }
      if (!kfs.empty()) {
        KeyFrame* partner = kfs[rng() % kfs.size()];
        if (!partner->bad) {
          for (int i = 0; i < 4 + static_cast<int>(rng() % 20); ++i) points.push_back(m.AddPoint({kf, partner}));
        }
      }
      for (MapPoint* p : points) {
        if (!p->bad && rng() % 8 == 0) m.map.ErasePoint(p);
      }
      kfs.push_back(kf);
      Map::UpdateConnections(kf);
      check_ordered(("after keyframe " + std::to_string(id)).c_str());
      if (id % 5 == 0) {
        m.map.EraseKeyFrame(kfs[1 + rng() % (kfs.size() - 1)]);
        check_ordered(("after a cull at keyframe " + std::to_string(id)).c_str());
      }
    }
    for (KeyFrame* kf : kfs) {
      if (!kf->bad) Map::UpdateConnections(kf);
    }
    for (KeyFrame* kf : kfs) {
      if (kf->bad) continue;
      SCOPED_TRACE("seed " + std::to_string(seed) + " keyframe " + std::to_string(kf->id()));
      EXPECT_EQ(ConnectionsById(kf), CountShared(kf));
      for (const auto& [other, w] : kf->connections) EXPECT_EQ(other->connections.at(kf), w);
    }
    check_ordered("after refreshing every keyframe");
    EXPECT_EQ(violations, 0) << "seed " << seed << ", first: " << first_violation;
  }
}

}  // namespace
}  // namespace attslam::map
