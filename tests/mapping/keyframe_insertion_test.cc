// Keyframe insertion: tracking's visibility counts, the observations of the matched points (skipping unknown,
// bad and duplicate ids), descriptor and geometry refresh, covisibility edges both ways; the initial map's two
// keyframes and points; the initial scale normalisation.
#include "runtime/mapping/keyframe_insertion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "kernels/common/isa.h"
#include "tests/map/map_test_util.h"

namespace attslam::mapping {
namespace {

using map::KeyFrame;
using map::MapPoint;
using map::test_util::ConnectionsById;
using map::test_util::MakeData;
using map::test_util::MapBuilder;
using map::test_util::PoseWithCentre;

PointRefresher Refresher() {
  return PointRefresher(kernels::Isa::kScalar, frontend::ScalePyramid::Make(8, 1.2));
}

TEST(InsertKeyFrame, AddsTheMatchedPointsObservationsCountsAndEdges) {
  MapBuilder m(40);
  KeyFrame* k1 = m.AddKeyFrame(1, {0, 0, 0});
  KeyFrame* k2 = m.AddKeyFrame(2, {1, 0, 0});
  const std::vector<MapPoint*> shared = m.Share({k1, k2}, 20);  // points 0 .. 19, at (0, 0, 5)
  m.UpdateAllConnections();
  shared[19]->bad = true;  // culled since tracking matched it

  map::NewKeyFrameMessage msg;
  msg.map_id = 3;
  msg.data = MakeData(3, 30);
  msg.T_c_w = PoseWithCentre({2, 0, 0});
  msg.point_ids.assign(30, map::kNoId);
  for (int i = 0; i < 16; ++i) msg.point_ids[i] = shared[i]->id;  // keypoints 0 .. 15 -> points 0 .. 15
  msg.point_ids[20] = 999;                                        // an id the map does not hold
  msg.point_ids[21] = shared[19]->id;                             // a bad point
  msg.point_ids[22] = shared[3]->id;                              // point 3 again: kf sees it at 3 already
  msg.visibility = {{shared[0]->id, 4, 3}, {shared[17]->id, 2, 0}, {shared[19]->id, 5, 5}, {999, 1, 1}};

  PointRefresher refresher = Refresher();
  KeyFrame* k3 = InsertKeyFrame(msg, &refresher, &m.map);
  ASSERT_EQ(k3, m.map.keyframe(3));
  EXPECT_EQ(k3->T_c_w.translation(), Eigen::Vector3d(-2, 0, 0));
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(k3->points[i], shared[i]) << i;
    EXPECT_EQ(shared[i]->ObservationIndex(k3), i) << i;
    EXPECT_EQ(shared[i]->observations.size(), 3u);
  }
  EXPECT_EQ(k3->points[20], nullptr);
  EXPECT_EQ(k3->points[21], nullptr);
  EXPECT_EQ(k3->points[22], nullptr);
  EXPECT_EQ(shared[19]->observations.size(), 2u);  // links of the bad point untouched

  // Counts: every point starts at visible = found = 1.
  EXPECT_EQ(shared[0]->visible, 5);
  EXPECT_EQ(shared[0]->found, 4);
  EXPECT_EQ(shared[17]->visible, 3);
  EXPECT_EQ(shared[17]->found, 1);
  EXPECT_EQ(shared[19]->visible, 1);  // bad: skipped
  EXPECT_EQ(shared[5]->visible, 1);

  // Geometry refreshed from three views at x = 0, 1, 2 of the point (0, 0, 5): the normal is the mean ray.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (double x : {0.0, 1.0, 2.0}) normal += Eigen::Vector3d(-x, 0, 5).normalized();
  EXPECT_NEAR((shared[0]->normal - normal.normalized()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((shared[16]->normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);  // not matched: untouched

  // Edges: 16 shared points with k1 and with k2, both ways (only k3's edges are recomputed).
  EXPECT_EQ(ConnectionsById(k3), (std::map<map::KeyFrameId, int>{{1, 16}, {2, 16}}));
  EXPECT_EQ(k1->connections.at(k3), 16);
  EXPECT_EQ(k2->connections.at(k3), 16);
  EXPECT_EQ(k1->BestCovisible(1), (std::vector<KeyFrame*>{k2}));
}

TEST(InsertKeyFrame, TheDescriptorIsRefreshedFromTheNewObservation) {
  // MakeData fills keypoint i's descriptor with byte i: the point's views are byte 0 (k1 kp 0, k2 kp 0) and,
  // new, byte 7 (k3 kp 7), 96 bits from the others. Medians of the rows {0, 0, 96}, {0, 0, 96}, {96, 96, 0}:
  // 0, 0, 96, so the descriptor is recomputed to byte 0, replacing the stale one.
  MapBuilder m(10);
  KeyFrame* k1 = m.AddKeyFrame(1, {0, 0, 0});
  KeyFrame* k2 = m.AddKeyFrame(2, {1, 0, 0});
  MapPoint* p = m.AddPoint({k1, k2});
  p->descriptor.fill(0xAB);  // stale
  map::NewKeyFrameMessage msg;
  msg.data = MakeData(3, 10);
  msg.T_c_w = PoseWithCentre({2, 0, 0});
  msg.point_ids.assign(10, map::kNoId);
  msg.point_ids[7] = p->id;
  PointRefresher refresher = Refresher();
  InsertKeyFrame(msg, &refresher, &m.map);
  std::array<std::uint8_t, 32> zero{};
  EXPECT_EQ(p->descriptor, zero);
}

TEST(InsertInitialMap, TwoKeyFramesAndOnePointPerTriangulatedPointInOrder) {
  map::Map m(5);
  map::InitialMapMessage msg;
  msg.map_id = 5;
  msg.kf1 = MakeData(10, 8, {0, 0, 0, 0, 0, 0, 0, 1});
  msg.kf2 = MakeData(11, 8);
  msg.T_c2_w = PoseWithCentre({0.5, 0, 0});
  msg.points_w = {{0, 0, 4}, {1, 0, 4}, {0, 1, 4}};
  msg.keypoints = {{7, 0}, {2, 5}, {4, 4}};
  PointRefresher refresher = Refresher();
  const InitialKeyFrames kfs = InsertInitialMap(msg, &refresher, &m);
  ASSERT_EQ(m.keyframes().size(), 2u);
  EXPECT_EQ(kfs.kf1->id(), 10);
  EXPECT_EQ(kfs.kf2->id(), 11);
  EXPECT_TRUE(kfs.kf1->fixed_forever);
  EXPECT_FALSE(kfs.kf2->fixed_forever);
  EXPECT_EQ(kfs.kf1->T_c_w.matrix(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(kfs.kf2->T_c_w.translation(), Eigen::Vector3d(-0.5, 0, 0));
  ASSERT_EQ(m.points().size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const MapPoint* p = m.points()[i].get();
    EXPECT_EQ(p->p_w, msg.points_w[i]);
    EXPECT_EQ(p->reference, kfs.kf2);  // ORB-SLAM: the second keyframe creates the initial points
    EXPECT_EQ(p->ObservationIndex(kfs.kf1), msg.keypoints[i].first);
    EXPECT_EQ(p->ObservationIndex(kfs.kf2), msg.keypoints[i].second);
    EXPECT_EQ(kfs.kf1->points[msg.keypoints[i].first], p);
  }
  // Point 0: reference kf2 (centre (0.5, 0, 0)) at distance sqrt(0.25 + 16), keypoint 0 of kf2 at level 0.
  EXPECT_NEAR(m.points()[0]->max_distance, std::sqrt(16.25), 1e-12);
  EXPECT_EQ(kfs.kf1->connections.at(kfs.kf2), 3);
  EXPECT_EQ(kfs.kf2->connections.at(kfs.kf1), 3);
}

TEST(ScaleInitialMap, MedianDepthBecomesOne) {
  MapBuilder m(10);
  KeyFrame* k1 = m.AddKeyFrame(1, {0, 0, 0});
  KeyFrame* k2 = m.AddKeyFrame(2, {0.4, 0, 0});
  std::vector<MapPoint*> points;
  for (double z : {2.0, 4.0, 6.0}) points.push_back(m.AddPoint({k1, k2}, {1, 0, z}));
  points[2]->bad = true;
  ScaleInitialMap(4.0, k2, points);
  EXPECT_EQ(k2->T_c_w.translation(), Eigen::Vector3d(-0.1, 0, 0));
  EXPECT_EQ(points[0]->p_w, Eigen::Vector3d(0.25, 0, 0.5));
  EXPECT_EQ(points[1]->p_w, Eigen::Vector3d(0.25, 0, 1.0));
  EXPECT_EQ(points[2]->p_w, Eigen::Vector3d(1, 0, 6));  // bad: left as it was
  EXPECT_EQ(k1->T_c_w.matrix(), Eigen::Matrix4d::Identity());
}

}  // namespace
}  // namespace attslam::mapping
