// BuildLocalMapSnapshot: which keyframes get in (the newest, its covisible window, the most recent, their best
// neighbours, capped), every good point of theirs once, slot tables both ways, observer lists restricted to the
// snapshot, the per-keyframe tracked-point counts, and independence from later map edits.
#include "runtime/map/local_map_snapshot.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "tests/map/map_test_util.h"

namespace attslam::map {
namespace {

using namespace attslam::map::test_util;  // NOLINT(build/namespaces)

std::set<KeyFrameId> SnapshotIds(const LocalMapSnapshot& s) {
  std::set<KeyFrameId> ids;
  for (const SnapshotKeyFrame& kf : s.keyframes) ids.insert(kf.id);
  return ids;
}

// Keyframes 1..12 in a chain (consecutive ones share 20 points), with extra edges:
//   5-10 share 30 (10's best neighbour is 5), 2-12 share 16 (2 is in 12's covisible window), 3-12 share 5 (below
//   15: not in 12's window), 5 points seen by 10, 11 and 12, and 4 points only 12 sees.
// Resulting `ordered`: 12: [11 (25), 2 (16)]; 11: [10 (25), 12 (25)]; 10: [5 (30), 11 (25), 9 (20)];
// 2: [1 (20), 3 (20), 12 (16)].
class ChainMap : public ::testing::Test {
 protected:
  void SetUp() override {
    for (KeyFrameId id = 1; id <= 12; ++id) kf_[id] = m_.AddKeyFrame(id, Eigen::Vector3d(0.1 * id, 0, 0));
    for (KeyFrameId id = 1; id < 12; ++id) m_.Share({kf_[id], kf_[id + 1]}, 20);
    m_.Share({kf_[5], kf_[10]}, 30);
    m_.Share({kf_[2], kf_[12]}, 16);
    m_.Share({kf_[3], kf_[12]}, 5);
    triple_ = m_.Share({kf_[10], kf_[11], kf_[12]}, 5);
    single_ = m_.Share({kf_[12]}, 4);
    m_.UpdateAllConnections();
  }

  MapBuilder m_;
  std::map<KeyFrameId, KeyFrame*> kf_;
  std::vector<MapPoint*> triple_, single_;
};

TEST_F(ChainMap, TheFixtureHasTheCovisibilityItDescribes) {
  EXPECT_EQ(OrderedById(kf_[12]), (std::vector<std::pair<KeyFrameId, int>>{{11, 25}, {2, 16}}));
  EXPECT_EQ(OrderedById(kf_[11]), (std::vector<std::pair<KeyFrameId, int>>{{10, 25}, {12, 25}}));
  EXPECT_EQ(OrderedById(kf_[10]), (std::vector<std::pair<KeyFrameId, int>>{{5, 30}, {11, 25}, {9, 20}}));
  EXPECT_EQ(OrderedById(kf_[2]), (std::vector<std::pair<KeyFrameId, int>>{{1, 20}, {3, 20}, {12, 16}}));
}

TEST_F(ChainMap, SelectsTheNewestItsWindowTheRecentAndTheirBestNeighbours) {
  SnapshotOptions o;
  o.recent_keyframes = 3;  // 12, 11, 10
  o.neighbours_per_keyframe = 1;
  auto snap = BuildLocalMapSnapshot(m_.map, kf_[12], 42, o);
  // 12; window 11, 2; recent 10; best neighbours: of 2 -> 1, of 10 -> 5. Not 3 (weak edge to 12 only, and 2's
  // second neighbour), 9 (10's third), 4 (a neighbour of a neighbour).
  EXPECT_EQ(SnapshotIds(*snap), (std::set<KeyFrameId>{1, 2, 5, 10, 11, 12}));
  EXPECT_EQ(snap->version, 42u);
  EXPECT_EQ(snap->map_id, 3);
  EXPECT_EQ(snap->map_keyframes, 12);
  EXPECT_EQ(snap->map_points, m_.map.NumGoodPoints());
  ASSERT_GE(snap->reference_slot, 0);
  EXPECT_EQ(snap->keyframes[snap->reference_slot].id, 12);

  o.neighbours_per_keyframe = 2;
  snap = BuildLocalMapSnapshot(m_.map, kf_[12], 43, o);
  EXPECT_EQ(SnapshotIds(*snap), (std::set<KeyFrameId>{1, 2, 3, 5, 10, 11, 12}));

  o.recent_keyframes = 6;  // 12 .. 7
  o.neighbours_per_keyframe = 0;
  snap = BuildLocalMapSnapshot(m_.map, kf_[12], 44, o);
  EXPECT_EQ(SnapshotIds(*snap), (std::set<KeyFrameId>{2, 7, 8, 9, 10, 11, 12}));
}

TEST_F(ChainMap, TheCapKeepsTheNewestAndItsStrongestCovisibleFirst) {
  SnapshotOptions o;
  o.recent_keyframes = 1;
  o.max_keyframes = 2;
  auto snap = BuildLocalMapSnapshot(m_.map, kf_[12], 1, o);
  EXPECT_EQ(SnapshotIds(*snap), (std::set<KeyFrameId>{11, 12}));
  EXPECT_EQ(snap->keyframes[snap->reference_slot].id, 12);
  o.max_keyframes = 5;
  snap = BuildLocalMapSnapshot(m_.map, kf_[12], 2, o);
  EXPECT_EQ(snap->keyframes.size(), 5u);
}

TEST_F(ChainMap, SlotTablesAndPointsAreConsistentAndEachPointIsInOnce) {
  SnapshotOptions o;
  o.recent_keyframes = 3;
  o.neighbours_per_keyframe = 1;
  const auto snap = BuildLocalMapSnapshot(m_.map, kf_[12], 1, o);
  ASSERT_EQ(snap->keyframe_slot_by_id.size(), snap->keyframes.size());
  std::set<const MapPoint*> expected_points;
  for (std::size_t s = 0; s < snap->keyframes.size(); ++s) {
    const SnapshotKeyFrame& skf = snap->keyframes[s];
    EXPECT_EQ(snap->KeyFrameSlot(skf.id), static_cast<int>(s));
    const KeyFrame* kf = m_.map.keyframe(skf.id);
    ASSERT_NE(kf, nullptr);
    EXPECT_EQ(skf.data, kf->data);  // shared, not copied
    EXPECT_TRUE(skf.T_c_w.matrix().isApprox(kf->T_c_w.matrix()));
    ASSERT_EQ(skf.point_slot.size(), kf->points.size());
    for (std::size_t i = 0; i < kf->points.size(); ++i) {
      const MapPoint* p = kf->points[i];
      if (p == nullptr || p->bad) {
        EXPECT_EQ(skf.point_slot[i], -1);
        continue;
      }
      expected_points.insert(p);
      ASSERT_GE(skf.point_slot[i], 0);
      EXPECT_EQ(skf.point_slot[i], snap->PointSlot(p->id));
      EXPECT_EQ(snap->points[skf.point_slot[i]].id, p->id);
    }
  }
  EXPECT_EQ(snap->points.size(), expected_points.size());
  EXPECT_EQ(snap->point_slot_by_id.size(), snap->points.size());
  std::set<PointId> ids;
  for (const SnapshotPoint& sp : snap->points) EXPECT_TRUE(ids.insert(sp.id).second) << "point " << sp.id << " twice";
  EXPECT_EQ(snap->KeyFrameSlot(4), -1);
  EXPECT_EQ(snap->KeyFrameSlot(99), -1);
  EXPECT_EQ(snap->PointSlot(-1), -1);
  // A point of the 3-4 link is seen by no chosen keyframe.
  EXPECT_EQ(snap->PointSlot(kf_[4]->points[0]->id), -1);
}

TEST_F(ChainMap, PointFieldsAreCopiedAndObserversAreTheSnapshotSlotsThatSeeThem) {
  MapPoint* p = triple_[0];
  p->p_w = Eigen::Vector3d(1.5, -2, 7);
  p->normal = Eigen::Vector3d(0, 0.6, 0.8);
  p->min_distance = 0.75;
  p->max_distance = 3.25;
  p->descriptor[0] = 0xAB;
  p->descriptor[31] = 0x5C;
  SnapshotOptions o;
  o.recent_keyframes = 3;
  o.neighbours_per_keyframe = 1;
  const auto snap = BuildLocalMapSnapshot(m_.map, kf_[12], 1, o);
  const int slot = snap->PointSlot(p->id);
  ASSERT_GE(slot, 0);
  const SnapshotPoint& sp = snap->points[slot];
  EXPECT_EQ(sp.p_w, p->p_w);
  EXPECT_EQ(sp.normal, p->normal);
  EXPECT_EQ(sp.min_distance, 0.75);
  EXPECT_EQ(sp.max_distance, 3.25);
  EXPECT_EQ(sp.descriptor, p->descriptor);
  EXPECT_EQ(sp.num_observations, 3);

  auto observers = [&](const SnapshotPoint& q) {
    std::set<KeyFrameId> out;
    for (std::uint32_t k = q.observer_begin; k < q.observer_begin + q.observer_count; ++k) {
      EXPECT_LT(snap->observer_slots[k], snap->keyframes.size());
      out.insert(snap->keyframes[snap->observer_slots[k]].id);
    }
    return out;
  };
  EXPECT_EQ(observers(sp), (std::set<KeyFrameId>{10, 11, 12}));
  EXPECT_EQ(sp.observer_count, 3u);
  // A 2-3 point: 3 is not in the snapshot, so only 2 is listed, while num_observations counts the whole map.
  const MapPoint* q = kf_[2]->points[20];  // 2's keypoints 0..19 are the 1-2 link, 20..39 the 2-3 link
  ASSERT_EQ(q->ObservationIndex(kf_[3]), 0);
  const SnapshotPoint& sq = snap->points[snap->PointSlot(q->id)];
  EXPECT_EQ(observers(sq), (std::set<KeyFrameId>{2}));
  EXPECT_EQ(sq.num_observations, 2);
  const SnapshotPoint& ss = snap->points[snap->PointSlot(single_[0]->id)];
  EXPECT_EQ(observers(ss), (std::set<KeyFrameId>{12}));
  EXPECT_EQ(ss.num_observations, 1);
  // Every point's observer list, against the map.
  for (const SnapshotPoint& x : snap->points) {
    const MapPoint* mp = m_.map.point(x.id);
    ASSERT_NE(mp, nullptr);
    std::set<KeyFrameId> expected;
    for (const auto& [kf, i] : mp->observations) {
      if (snap->KeyFrameSlot(kf->id()) >= 0) expected.insert(kf->id());
    }
    EXPECT_EQ(observers(x), expected) << "point " << x.id;
    EXPECT_EQ(x.observer_count, expected.size()) << "point " << x.id;
  }
}

TEST_F(ChainMap, TrackedPointCountsAndCovisibleSlots) {
  SnapshotOptions o;
  o.recent_keyframes = 3;
  o.neighbours_per_keyframe = 1;
  const auto snap = BuildLocalMapSnapshot(m_.map, kf_[12], 1, o);
  const SnapshotKeyFrame& k12 = snap->keyframes[snap->KeyFrameSlot(12)];
  // 12 sees 20 (11-12) + 16 (2-12) + 5 (3-12) + 5 triple points with >= 2 observers, 4 with one.
  EXPECT_EQ(k12.points_with_2_observations, 46);
  EXPECT_EQ(k12.points_with_3_observations, 5);
  const SnapshotKeyFrame& k1 = snap->keyframes[snap->KeyFrameSlot(1)];
  EXPECT_EQ(k1.points_with_2_observations, 20);
  EXPECT_EQ(k1.points_with_3_observations, 0);
  auto ids = [&](const SnapshotKeyFrame& k) {
    std::vector<KeyFrameId> out;
    for (int s : k.covisible) out.push_back(snap->keyframes[s].id);
    return out;
  };
  EXPECT_EQ(ids(k12), (std::vector<KeyFrameId>{11, 2}));
  EXPECT_EQ(ids(snap->keyframes[snap->KeyFrameSlot(10)]), (std::vector<KeyFrameId>{5, 11}));  // 9 is not in
  EXPECT_EQ(ids(snap->keyframes[snap->KeyFrameSlot(2)]), (std::vector<KeyFrameId>{1, 12}));   // nor 3
}

TEST_F(ChainMap, LaterMapEditsDoNotReachAPublishedSnapshot) {
  const auto snap = BuildLocalMapSnapshot(m_.map, kf_[12], 1, SnapshotOptions{});
  MapPoint* p = triple_[1];
  const int slot = snap->PointSlot(p->id);
  ASSERT_GE(slot, 0);
  const Eigen::Vector3d before = snap->points[slot].p_w;
  p->p_w += Eigen::Vector3d(1, 1, 1);
  m_.map.ErasePoint(p);
  kf_[12]->T_c_w = PoseWithCentre({9, 9, 9});
  EXPECT_EQ(snap->points[slot].p_w, before);
  EXPECT_EQ(snap->points[slot].num_observations, 3);
  EXPECT_EQ(snap->PointSlot(p->id), slot);
  EXPECT_TRUE(snap->keyframes[snap->reference_slot].T_c_w.translation().isApprox(Eigen::Vector3d(-1.2, 0, 0)));
}

// Keyframes 1..5 in a chain, 20 points seen by 3, 4 and 5; keyframe 4 erased.
TEST(LocalMapSnapshot, ErasedKeyFramesAndTheirLostPointsAreLeftOut) {
  MapBuilder m;
  std::map<KeyFrameId, KeyFrame*> kf;
  for (KeyFrameId id = 1; id <= 5; ++id) kf[id] = m.AddKeyFrame(id);
  std::map<KeyFrameId, std::vector<MapPoint*>> link;
  for (KeyFrameId id = 1; id < 5; ++id) link[id] = m.Share({kf[id], kf[id + 1]}, 20);
  m.Share({kf[3], kf[4], kf[5]}, 20);
  m.UpdateAllConnections();
  m.map.EraseKeyFrame(kf[4]);
  SnapshotOptions o;
  o.recent_keyframes = 2;  // 5 and, skipping the bad 4, 3
  o.neighbours_per_keyframe = 0;
  const auto snap = BuildLocalMapSnapshot(m.map, kf[5], 1, o);
  EXPECT_EQ(SnapshotIds(*snap), (std::set<KeyFrameId>{3, 5}));
  EXPECT_EQ(snap->map_keyframes, 4);
  for (MapPoint* p : link[4]) EXPECT_EQ(snap->PointSlot(p->id), -1) << "point " << p->id << " died with 4";
  for (MapPoint* p : link[3]) EXPECT_EQ(snap->PointSlot(p->id), -1) << "point " << p->id << " died with 4";
  const SnapshotKeyFrame& k5 = snap->keyframes[snap->reference_slot];
  EXPECT_EQ(k5.id, 5);
  EXPECT_EQ(k5.points_with_2_observations, 20);
  EXPECT_EQ(k5.points_with_3_observations, 0);  // the triple points are down to 3 and 5
  o.recent_keyframes = 3;
  EXPECT_EQ(SnapshotIds(*BuildLocalMapSnapshot(m.map, kf[5], 2, o)), (std::set<KeyFrameId>{2, 3, 5}));
}

// SnapshotOptions: "the newest keyframes are always in" -- also when the newest keyframe's covisible window alone
// would fill max_keyframes.
TEST(LocalMapSnapshot, RecentKeyFramesAreInEvenWhenTheWindowFillsTheCap) {
  MapBuilder m;
  std::map<KeyFrameId, KeyFrame*> kf;
  for (KeyFrameId id = 1; id <= 6; ++id) kf[id] = m.AddKeyFrame(id);
  m.Share({kf[6], kf[1]}, 30);
  m.Share({kf[6], kf[2]}, 29);
  m.Share({kf[6], kf[3]}, 28);
  m.Share({kf[6], kf[5]}, 20);
  m.UpdateAllConnections();
  SnapshotOptions o;
  o.recent_keyframes = 2;  // 6 and 5
  o.neighbours_per_keyframe = 0;
  o.max_keyframes = 3;
  const auto snap = BuildLocalMapSnapshot(m.map, kf[6], 1, o);
  const std::set<KeyFrameId> ids = SnapshotIds(*snap);
  EXPECT_EQ(ids.size(), 3u);
  EXPECT_EQ(ids.count(6), 1u);
  EXPECT_EQ(ids.count(5), 1u) << "keyframe 5, the second newest, is not in the snapshot";
}

}  // namespace
}  // namespace attslam::map
