// Map: keyframe and point storage, observations both ways, erasing, merging and point geometry, on hand-built maps
// whose expected state is counted by hand (the covisibility graph: covisibility_test.cc).
#include "runtime/map/map_types.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "runtime/core/lie.h"
#include "tests/map/map_test_util.h"

namespace attslam::map {
namespace {

using namespace attslam::map::test_util;  // NOLINT(build/namespaces)

// ---------------------------------------------------------------------------------------------------------------
// Storage

TEST(MapStorage, KeyFramesAreLookedUpByIdAndOnlyTheFirstIsTheGauge) {
  Map map(7);
  EXPECT_EQ(map.map_id(), 7);
  KeyFrame* a = map.AddKeyFrame(MakeData(40, 12), PoseWithCentre({1, 2, 3}));
  KeyFrame* b = map.AddKeyFrame(MakeData(41, 5), PoseWithCentre({0, 0, 0}));
  EXPECT_EQ(map.NumGoodKeyFrames(), 2);
  EXPECT_EQ(map.keyframe(40), a);
  EXPECT_EQ(map.keyframe(41), b);
  EXPECT_EQ(map.keyframe(42), nullptr);
  EXPECT_EQ(map.keyframe(kNoId), nullptr);
  EXPECT_TRUE(a->fixed_forever);
  EXPECT_FALSE(b->fixed_forever);
  ASSERT_EQ(a->points.size(), 12u);
  ASSERT_EQ(b->points.size(), 5u);
  for (const MapPoint* p : a->points) EXPECT_EQ(p, nullptr);
  EXPECT_TRUE(a->center().isApprox(Eigen::Vector3d(1, 2, 3)));
  ASSERT_EQ(map.keyframes().size(), 2u);
  EXPECT_EQ(map.keyframes()[0].get(), a);
  EXPECT_EQ(map.keyframes()[1].get(), b);
}

TEST(MapStorage, PointIdsAreDenseStorageIndices) {
  MapBuilder m;
  KeyFrame* kf = m.AddKeyFrame(1);
  for (int i = 0; i < 4; ++i) {
    MapPoint* p = m.map.AddPoint(Eigen::Vector3d(i, 0, 1), kf);
    EXPECT_EQ(p->id, i);
    EXPECT_EQ(m.map.point(i), p);
    EXPECT_EQ(p->reference, kf);
    EXPECT_EQ(p->first_keyframe, 1);
    EXPECT_TRUE(p->observations.empty());
  }
  EXPECT_EQ(m.map.point(-1), nullptr);
  EXPECT_EQ(m.map.point(4), nullptr);
  EXPECT_EQ(m.map.NumGoodPoints(), 4);
  MapPoint* erased = m.map.point(2);
  ASSERT_NE(erased, nullptr);
  m.map.ErasePoint(erased);
  EXPECT_EQ(m.map.point(2), erased);  // still stored, marked bad
  EXPECT_TRUE(erased->bad);
  EXPECT_EQ(m.map.AddPoint(Eigen::Vector3d::Zero(), kf)->id, 4);
}

// ---------------------------------------------------------------------------------------------------------------
// Observations

TEST(MapObservations, AddAndEraseLinkBothDirections) {
  MapBuilder m;
  KeyFrame* a = m.AddKeyFrame(1);
  KeyFrame* b = m.AddKeyFrame(2);
  KeyFrame* c = m.AddKeyFrame(3);
  MapPoint* p = m.map.AddPoint(Eigen::Vector3d(0, 0, 4), a);
  Map::AddObservation(p, a, 7);
  Map::AddObservation(p, b, 3);
  EXPECT_EQ(a->points[7], p);
  EXPECT_EQ(b->points[3], p);
  EXPECT_EQ(p->ObservationIndex(a), 7);
  EXPECT_EQ(p->ObservationIndex(b), 3);
  EXPECT_EQ(p->ObservationIndex(c), -1);

  Map::EraseObservation(p, c);  // not an observer: nothing changes
  EXPECT_EQ(p->observations.size(), 2u);

  Map::EraseObservation(p, b);
  EXPECT_EQ(b->points[3], nullptr);
  EXPECT_EQ(a->points[7], p);
  ASSERT_EQ(p->observations.size(), 1u);
  EXPECT_EQ(p->observations[0].first, a);
  EXPECT_FALSE(p->bad);  // erasing an observation never erases the point itself
  EXPECT_EQ(m.map.NumGoodPoints(), 1);
}

TEST(MapObservations, ErasingTheReferenceObservationMovesTheReferenceToAnObserver) {
  MapBuilder m;
  KeyFrame* a = m.AddKeyFrame(1);
  KeyFrame* b = m.AddKeyFrame(2);
  KeyFrame* c = m.AddKeyFrame(3);
  MapPoint* p = m.AddPoint({a, b, c});
  ASSERT_EQ(p->reference, a);
  Map::EraseObservation(p, a);
  ASSERT_NE(p->reference, nullptr);
  EXPECT_NE(p->reference, a);
  EXPECT_GE(p->ObservationIndex(p->reference), 0);
  EXPECT_EQ(p->first_keyframe, 1);  // the creator's id is history, not the current reference
}

TEST(MapObservations, EraseDoesNotClearASlotThatNowHoldsAnotherPoint) {
  MapBuilder m;
  KeyFrame* a = m.AddKeyFrame(1);
  MapPoint* p = m.map.AddPoint(Eigen::Vector3d::Zero(), a);
  MapPoint* q = m.map.AddPoint(Eigen::Vector3d::Zero(), a);
  Map::AddObservation(p, a, 4);
  Map::AddObservation(q, a, 4);  // keypoint 4 re-assigned to q
  Map::EraseObservation(p, a);
  EXPECT_EQ(a->points[4], q);
  EXPECT_TRUE(p->observations.empty());
}

TEST(MapObservations, NumPointsWithObservationsCountsGoodPointsByObservers) {
  MapBuilder m;
  KeyFrame* a = m.AddKeyFrame(1);
  KeyFrame* b = m.AddKeyFrame(2);
  KeyFrame* c = m.AddKeyFrame(3);
  m.Share({a}, 4);
  m.Share({a, b}, 3);
  const std::vector<MapPoint*> three = m.Share({a, b, c}, 2);
  EXPECT_EQ(a->NumPointsWithObservations(1), 9);
  EXPECT_EQ(a->NumPointsWithObservations(2), 5);
  EXPECT_EQ(a->NumPointsWithObservations(3), 2);
  EXPECT_EQ(a->NumPointsWithObservations(4), 0);
  m.map.ErasePoint(three[0]);
  EXPECT_EQ(a->NumPointsWithObservations(3), 1);
  EXPECT_EQ(c->NumPointsWithObservations(1), 1);
}

// ---------------------------------------------------------------------------------------------------------------
// ErasePoint

TEST(MapErasePoint, UnlinksEveryObserverAndCountsOnce) {
  MapBuilder m;
  KeyFrame* a = m.AddKeyFrame(1);
  KeyFrame* b = m.AddKeyFrame(2);
  MapPoint* p = m.AddPoint({a, b});
  MapPoint* keep = m.AddPoint({a, b});
  m.map.ErasePoint(p);
  EXPECT_TRUE(p->bad);
  EXPECT_TRUE(p->observations.empty());
  EXPECT_EQ(a->points[0], nullptr);
  EXPECT_EQ(b->points[0], nullptr);
  EXPECT_EQ(a->points[1], keep);
  EXPECT_EQ(m.map.NumGoodPoints(), 1);
  m.map.ErasePoint(p);
  EXPECT_EQ(m.map.NumGoodPoints(), 1);
}

// ---------------------------------------------------------------------------------------------------------------
// Merge

TEST(MapMerge, KeepsThePointWithMoreObservationsAndMovesTheOthers) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  KeyFrame* k4 = m.AddKeyFrame(4);
  MapPoint* a = m.AddPoint({k1, k2});      // k1:0, k2:0
  MapPoint* b = m.AddPoint({k2, k3, k4});  // k2:1, k3:0, k4:0
  a->visible = 5;
  a->found = 2;
  b->visible = 7;
  b->found = 4;
  EXPECT_EQ(m.map.Merge(a, b), b);  // b has more observations, though it is the second argument
  EXPECT_TRUE(a->bad);
  EXPECT_TRUE(a->observations.empty());
  EXPECT_FALSE(b->bad);
  EXPECT_EQ(m.map.NumGoodPoints(), 1);
  // k1 moves to b; k2 already sees b (keypoint 1) so a's keypoint 0 there is freed, not duplicated.
  ASSERT_EQ(b->observations.size(), 4u);
  EXPECT_EQ(b->ObservationIndex(k1), 0);
  EXPECT_EQ(b->ObservationIndex(k2), 1);
  EXPECT_EQ(b->ObservationIndex(k3), 0);
  EXPECT_EQ(b->ObservationIndex(k4), 0);
  EXPECT_EQ(k1->points[0], b);
  EXPECT_EQ(k2->points[0], nullptr);
  EXPECT_EQ(k2->points[1], b);
  EXPECT_EQ(b->visible, 12);
  EXPECT_EQ(b->found, 6);
  int k2_observations = 0;
  for (const auto& [kf, i] : b->observations) k2_observations += kf == k2;
  EXPECT_EQ(k2_observations, 1);
}

TEST(MapMerge, TieKeepsTheFirstArgumentAndSelfMergeIsANoOp) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  MapPoint* a = m.AddPoint({k1, k2});
  MapPoint* b = m.AddPoint({k2, k3});
  EXPECT_EQ(m.map.Merge(a, a), a);
  EXPECT_FALSE(a->bad);
  EXPECT_EQ(m.map.NumGoodPoints(), 2);
  EXPECT_EQ(m.map.Merge(a, b), a);
  EXPECT_TRUE(b->bad);
  EXPECT_EQ(a->observations.size(), 3u);
  EXPECT_EQ(k3->points[0], a);  // k3's only keypoint was b's
  EXPECT_EQ(m.map.NumGoodPoints(), 1);
}

TEST(MapMerge, BothPointsSeenByEveryKeyFrameLeaveOneObservationEach) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  MapPoint* a = m.AddPoint({k1, k2});  // keypoint 0 in both
  MapPoint* b = m.AddPoint({k1, k2});  // keypoint 1 in both
  MapPoint* keep = m.map.Merge(a, b);
  ASSERT_EQ(keep, a);
  EXPECT_EQ(a->observations.size(), 2u);
  EXPECT_EQ(k1->points[0], a);
  EXPECT_EQ(k1->points[1], nullptr);
  EXPECT_EQ(k2->points[1], nullptr);
  Map::UpdateConnections(k1);
  EXPECT_EQ(ConnectionsById(k1), (std::map<KeyFrameId, int>{{2, 1}}));  // one point shared, not two
}

// ---------------------------------------------------------------------------------------------------------------
// EraseKeyFrame

TEST(MapEraseKeyFrame, TheFirstKeyFrameIsNeverErased) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  MapPoint* p = m.AddPoint({k1, k2});
  m.map.EraseKeyFrame(k1);
  EXPECT_FALSE(k1->bad);
  EXPECT_EQ(m.map.NumGoodKeyFrames(), 2);
  EXPECT_EQ(k1->points[0], p);
  EXPECT_FALSE(p->bad);
}

// An erased keyframe keeps its pose relative to its nearest good covisible keyframe (by frame index; the heavier
// edge on a tie), so the frames tracked against it follow what bundle adjustment later does to that neighbour,
// through a chain of erased keyframes too.
TEST(MapEraseKeyFrame, AnErasedKeyFrameFollowsItsParentsFinalPose) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1, Eigen::Vector3d(0, 0, 0));
  KeyFrame* k2 = m.AddKeyFrame(2, Eigen::Vector3d(0.1, 0, 0));
  KeyFrame* k3 = m.AddKeyFrame(3, Eigen::Vector3d(0.2, 0, 0));
  KeyFrame* k4 = m.AddKeyFrame(4, Eigen::Vector3d(0.3, 0, 0));
  m.Share({k1, k3}, 30);  // the heaviest edge of k3, but 20 frames away
  m.Share({k2, k3}, 20);
  m.Share({k3, k4}, 16);  // as near as k2, lighter
  m.Share({k2, k4}, 25);
  m.Share({k1, k2, k4}, 20);
  m.UpdateAllConnections();
  const SE3d k3_at_erase = k3->T_c_w;
  m.map.EraseKeyFrame(k3);
  ASSERT_EQ(k3->parent, k2);
  EXPECT_TRUE(k3->FinalPose().matrix().isApprox(k3_at_erase.matrix(), 1e-12));

  // BA moves and turns k2: k3 moves with it.
  k2->T_c_w = SE3d(ExpSO3(Eigen::Vector3d(0, 0.05, 0)), Eigen::Vector3d(-0.12, 0.01, 0));
  const SE3d expected = k3_at_erase * SE3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0, 0)) * k2->T_c_w;
  EXPECT_TRUE(k3->FinalPose().matrix().isApprox(expected.matrix(), 1e-12));

  // k2 erased in turn: its parent is k1 (10 frames away; k4, which shares more, is 20), and k3 follows the chain.
  const SE3d k2_at_erase = k2->T_c_w;
  m.map.EraseKeyFrame(k2);
  ASSERT_EQ(k2->parent, k1);
  const SE3d T_k2_k1 = k2_at_erase * k1->T_c_w.inverse();
  k1->T_c_w = SE3d(ExpSO3(Eigen::Vector3d(0.02, 0, 0.01)), Eigen::Vector3d(0.03, 0, 0.02));
  EXPECT_TRUE(
      k3->FinalPose().matrix().isApprox((expected * k2_at_erase.inverse() * T_k2_k1 * k1->T_c_w).matrix(), 1e-12));
  EXPECT_TRUE(k4->FinalPose().matrix().isApprox(k4->T_c_w.matrix(), 0.0)) << "a good keyframe's is its own";
}

TEST(MapEraseKeyFrame, UnlinksPointsAndErasesThoseLeftWithOneView) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  const std::vector<MapPoint*> two = m.Share({k2, k3}, 16);        // k3 keeps a single view of these
  const std::vector<MapPoint*> three = m.Share({k1, k2, k3}, 20);  // these keep two views
  const std::vector<MapPoint*> other = m.Share({k1, k3}, 3);       // k2 never saw these
  m.UpdateAllConnections();
  ASSERT_EQ(ConnectionsById(k3), (std::map<KeyFrameId, int>{{1, 23}, {2, 36}}));

  m.map.EraseKeyFrame(k2);
  EXPECT_TRUE(k2->bad);
  EXPECT_EQ(m.map.NumGoodKeyFrames(), 2);
  EXPECT_EQ(m.map.NumGoodPoints(), 23);
  for (const MapPoint* p : k2->points) EXPECT_EQ(p, nullptr);
  for (MapPoint* p : two) {
    EXPECT_TRUE(p->bad);
    EXPECT_TRUE(p->observations.empty());
  }
  for (int i = 0; i < 16; ++i) EXPECT_EQ(k3->points[i], nullptr) << "keypoint " << i;
  for (MapPoint* p : three) {
    EXPECT_FALSE(p->bad);
    EXPECT_EQ(p->observations.size(), 2u);
    EXPECT_EQ(p->ObservationIndex(k2), -1);
  }
  // Connections to the erased keyframe are gone both ways; the k1-k3 edge is untouched.
  EXPECT_TRUE(k2->connections.empty());
  EXPECT_TRUE(k2->ordered.empty());
  EXPECT_EQ(ConnectionsById(k1), (std::map<KeyFrameId, int>{{3, 23}}));
  EXPECT_EQ(ConnectionsById(k3), (std::map<KeyFrameId, int>{{1, 23}}));
  EXPECT_EQ(OrderedById(k3), (std::vector<std::pair<KeyFrameId, int>>{{1, 23}}));
  EXPECT_EQ(CountShared(k3), ConnectionsById(k3));

  m.map.EraseKeyFrame(k2);  // twice: counted once
  EXPECT_EQ(m.map.NumGoodKeyFrames(), 2);
  EXPECT_EQ(m.map.NumGoodPoints(), 23);
}

TEST(MapEraseKeyFrame, APointWhoseReferenceIsErasedGetsAGoodObserverAsReference) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1, {0, 0, 0});
  KeyFrame* k2 = m.AddKeyFrame(2, {1, 0, 0});
  KeyFrame* k3 = m.AddKeyFrame(3, {2, 0, 0});
  KeyFrame* k4 = m.AddKeyFrame(4, {3, 0, 0});
  MapPoint* p = m.AddPoint({k2, k3, k4}, Eigen::Vector3d(2, 0, 4));
  ASSERT_EQ(p->reference, k2);
  m.map.EraseKeyFrame(k2);
  ASSERT_FALSE(p->bad);
  ASSERT_NE(p->reference, nullptr);
  EXPECT_FALSE(p->reference->bad);
  EXPECT_GE(p->ObservationIndex(p->reference), 0);
  // The geometry now follows the new reference: its distance times s^level (level 0 here).
  const frontend::ScalePyramid pyramid = frontend::ScalePyramid::Make(8, 1.2);
  Map::UpdatePointGeometry(p, pyramid);
  const double d = (p->p_w - p->reference->center()).norm();
  EXPECT_NEAR(p->max_distance, d, 1e-12);
  (void)k1;
}

TEST(MapEraseKeyFrame, NeighboursKeepTheirBestConnectionInOrdered) {
  // k3's only edge reaching 15 is to k2; its weaker edge to k1 is not in `ordered` while k2 is. Once k2 goes,
  // k1 is k3's single best connection and the contract says `ordered` holds it.
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  m.Share({k1, k2, k3}, 5);
  m.Share({k2, k3}, 20);
  m.UpdateAllConnections();
  ASSERT_EQ(OrderedById(k3), (std::vector<std::pair<KeyFrameId, int>>{{2, 25}}));
  m.map.EraseKeyFrame(k2);
  ASSERT_EQ(ConnectionsById(k3), (std::map<KeyFrameId, int>{{1, 5}}));
  EXPECT_EQ(OrderedById(k3), ExpectedOrdered(ConnectionsById(k3)))
      << "k3->ordered is " << Describe(OrderedById(k3)) << " but k3 still has connections";
  EXPECT_EQ(k3->BestCovisible(-1).size(), 1u);
}

// ---------------------------------------------------------------------------------------------------------------
// UpdatePointGeometry

TEST(MapPointGeometry, NormalIsTheMeanUnitRayAndTheRangeFollowsTheReferenceLevel) {
  Map map(1);
  KeyFrame* k1 = map.AddKeyFrame(MakeData(1, 10, {0, 0, 0, 3}), PoseWithCentre({0, 0, 0}));
  KeyFrame* k2 = map.AddKeyFrame(MakeData(2, 10), PoseWithCentre({4, 0, 0}));
  const Eigen::Vector3d X(0, 0, 3);
  MapPoint* p = map.AddPoint(X, k1);
  Map::AddObservation(p, k1, 3);  // level 3 in the reference
  Map::AddObservation(p, k2, 0);
  const frontend::ScalePyramid pyramid = frontend::ScalePyramid::Make(8, 1.2);
  Map::UpdatePointGeometry(p, pyramid);
  // Rays: (0,0,3)/3 = (0,0,1) and (-4,0,3)/5 = (-0.8,0,0.6); their sum (-0.8,0,1.6) normalised.
  const Eigen::Vector3d expected = Eigen::Vector3d(-0.8, 0, 1.6).normalized();
  EXPECT_TRUE(p->normal.isApprox(expected, 1e-12)) << p->normal.transpose();
  EXPECT_NEAR(p->normal.norm(), 1.0, 1e-12);
  // d = 3 to the reference centre, level 3: max = 3 * 1.2^3, min = max / 1.2^7.
  EXPECT_NEAR(p->max_distance, 3.0 * std::pow(1.2, 3), 1e-12);
  EXPECT_NEAR(p->min_distance, 3.0 * std::pow(1.2, 3) / std::pow(1.2, 7), 1e-12);
}

TEST(MapPointGeometry, BadOrUnobservedPointsAreLeftAlone) {
  MapBuilder m;
  KeyFrame* k1 = m.AddKeyFrame(1);
  MapPoint* lonely = m.map.AddPoint(Eigen::Vector3d(1, 1, 1), k1);
  lonely->min_distance = 0.25;
  lonely->max_distance = 0.5;
  const frontend::ScalePyramid pyramid = frontend::ScalePyramid::Make(8, 1.2);
  Map::UpdatePointGeometry(lonely, pyramid);
  EXPECT_EQ(lonely->max_distance, 0.5);
  EXPECT_EQ(lonely->min_distance, 0.25);
  EXPECT_EQ(lonely->normal, Eigen::Vector3d::UnitZ());
  MapPoint* bad = m.AddPoint({k1}, Eigen::Vector3d(3, 0, 0));
  bad->bad = true;
  Map::UpdatePointGeometry(bad, pyramid);
  EXPECT_EQ(bad->max_distance, 0.0);
  EXPECT_EQ(bad->normal, Eigen::Vector3d::UnitZ());
}

}  // namespace
}  // namespace attslam::map
