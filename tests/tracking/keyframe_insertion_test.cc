// KeyFrameInserter: which snapshot keyframe is the reference, the decision inputs it assembles (checked through
// verdicts whose clause is known), and the NewKeyFrameMessage it builds from a tracked frame.
#include "runtime/tracking/keyframe_insertion.h"

#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "runtime/tracking/tracking_state.h"
#include "tests/tracking/tracking_test_util.h"

namespace attslam::tracking {
namespace {

using namespace test_util;  // NOLINT(build/namespaces)

// Map 4: keyframes 20, 21, 22 at slots 0..2 (the newest, 22, is the snapshot's reference slot).
std::shared_ptr<const map::LocalMapSnapshot> ThreeKeyFrames() {
  SnapshotBuilder b(/*map_id=*/4);
  for (int id = 20; id <= 22; ++id) b.AddKeyFrame(id, SE3d());
  for (int p = 0; p < 4; ++p) b.AddPoint(500 + p, {0, 0, 5});
  return b.Build();
}

TEST(KeyFrameInserter, TheReferenceIsFoundByIdOrElseTheNewestKeyFrameStandsIn) {
  const auto snap = ThreeKeyFrames();
  KeyFrameInserter k(KeyFrameDecisionOptions{});
  EXPECT_EQ(k.reference(), map::kNoId);
  EXPECT_EQ(k.ReferenceSlot(snap.get(), 4), 2);  // no reference yet: the newest
  k.set_reference(20);
  EXPECT_EQ(k.ReferenceSlot(snap.get(), 4), 0);
  k.set_reference(99);  // culled or out of the window
  EXPECT_EQ(k.ReferenceSlot(snap.get(), 4), 2);
  EXPECT_EQ(k.ReferenceSlot(snap.get(), 5), -1);  // a snapshot of another map
  EXPECT_EQ(k.ReferenceSlot(nullptr, 4), -1);
  SnapshotBuilder empty(4);
  EXPECT_EQ(k.ReferenceSlot(empty.Build().get(), 4), -1);
}

TEST(KeyFrameInserter, DecideSeesTheFrameTheReferenceAndTheMapping) {
  KeyFrameDecisionOptions o;  // ORB-SLAM: max_frames 20, ref_ratio 0.9, min_inliers 15
  KeyFrameInserter k(o);
  k.KeyFrameMade(/*frame_index=*/100, /*id=*/7, SE3d());
  EXPECT_EQ(k.last_keyframe_frame(), 100);
  EXPECT_EQ(k.reference(), 7);
  map::SnapshotKeyFrame ref;
  ref.points_with_2_observations = 200;
  ref.points_with_3_observations = 50;
  TrackedFrame f;
  f.index = 101;  // c1b: one frame after the keyframe, mapping idle
  const std::optional<double> alpha;  // the entropy criterion abstains (and is off): ORB-SLAM's rules alone
  constexpr std::int64_t kNone = TrackingStateMachine::kNoRecovery;
  // 40 inliers: below 0.9 * 200 (the 2-observation count, for a map of 2 keyframes) and 0.9 * 50 = 45 (the
  // 3-observation count, for 3 keyframes or more).
  EXPECT_EQ(k.Decide(f, ref, 2, 40, true, alpha, kNone).verdict, KeyFrameVerdict::kInsert);
  EXPECT_EQ(k.Decide(f, ref, 3, 40, true, alpha, kNone).verdict, KeyFrameVerdict::kInsert);
  // 46 inliers: below 180 with 2 keyframes, not below 45 with 3: the map size picks the reference count.
  EXPECT_EQ(k.Decide(f, ref, 2, 46, true, alpha, kNone).verdict, KeyFrameVerdict::kInsert);
  EXPECT_EQ(k.Decide(f, ref, 3, 46, true, alpha, kNone).verdict, KeyFrameVerdict::kNo);
  // 15 inliers: not more than min_inliers.
  EXPECT_EQ(k.Decide(f, ref, 3, 15, true, alpha, kNone).verdict, KeyFrameVerdict::kNo);
  // Busy mapping: c1b fails; c1a needs 20 frames since the last keyframe (frame 100).
  EXPECT_EQ(k.Decide(f, ref, 3, 40, false, alpha, kNone).verdict, KeyFrameVerdict::kNo);
  f.index = 120;
  EXPECT_EQ(k.Decide(f, ref, 3, 40, false, alpha, kNone).verdict, KeyFrameVerdict::kWantedButMappingBusy);
  // A recovery 5 frames ago in a map of 30 keyframes: no keyframe.
  EXPECT_EQ(k.Decide(f, ref, 30, 40, true, alpha, 115).verdict, KeyFrameVerdict::kNo);
  EXPECT_EQ(k.Decide(f, ref, 30, 40, true, alpha, 100).verdict, KeyFrameVerdict::kInsert);
}

TEST(KeyFrameInserter, InsertBuildsTheMessageAndTheNewKeyFrameBecomesTheReference) {
  const auto snap = ThreeKeyFrames();
  TrackedFrame f;
  for (int i = 0; i < 5; ++i) AddKeypoint(&f, {50.0 + 30 * i, 60.0}, Descriptor{});
  Finish(&f);
  f.index = 42;
  f.stamp = 4200;
  f.T_c_w = PoseWithCentre({1, 2, 3});
  f.weights[3] = 0.25f;
  f.point_slot = {2, -1, 0, 3, -1};
  KeyFrameInserter k(KeyFrameDecisionOptions{});
  k.set_reference(21);
  KeyFrameIds ids;
  ids.Next();
  ids.Next();
  const map::NewKeyFrameMessage m = k.Insert(4, f, *snap, &ids);
  EXPECT_EQ(m.map_id, 4);
  ASSERT_NE(m.data, nullptr);
  EXPECT_EQ(m.data->id, 2);
  EXPECT_EQ(ids.peek(), 3);
  EXPECT_EQ(m.data->frame_index, 42);
  EXPECT_EQ(m.data->stamp, 4200);
  EXPECT_EQ(m.data->features.undistorted, f.features.undistorted);
  EXPECT_EQ(m.data->weights, f.weights);
  EXPECT_EQ(m.T_c_w.translation(), Eigen::Vector3d(-1, -2, -3));
  EXPECT_EQ(m.point_ids, (std::vector<map::PointId>{502, map::kNoId, 500, 503, map::kNoId}));
  EXPECT_TRUE(m.visibility.empty());  // the caller adds the local map's counts
  EXPECT_EQ(k.reference(), 2);
  EXPECT_EQ(k.last_keyframe_frame(), 42);
}

// MotionSince: the baseline from the last keyframe made over the median depth of the frame's matched points, and
// the rotation between the two views.
TEST(KeyFrameInserter, MotionSinceTheLastKeyFrameIsBaselineOverMedianDepthAndRotation) {
  // Points straight ahead of the world origin at depths 4, 10 and 30 (median 10).
  SnapshotBuilder b(/*map_id=*/1);
  b.AddKeyFrame(1, SE3d());
  const int p4 = b.AddPoint(1, {0, 0, 4}), p10 = b.AddPoint(2, {0, 0, 10}), p30 = b.AddPoint(3, {0, 0, 30});
  const auto snap = b.Build();
  KeyFrameInserter k(KeyFrameDecisionOptions{});
  TrackedFrame f;
  f.point_slot = {p4, -1, p10, p30};
  EXPECT_FALSE(k.MotionSince(f, *snap).has_value());  // no keyframe made yet
  k.KeyFrameMade(100, 1, SE3d());

  // The camera centre 0.05 to the side (T_c_w translation -0.05 x): baseline 0.05, median depth 10.
  f.T_c_w = SE3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.05, 0, 0));
  std::optional<MotionSinceKeyFrame> m = k.MotionSince(f, *snap);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->baseline_depth_ratio, 0.005, 1e-12);
  EXPECT_NEAR(m->rotation_deg, 0.0, 1e-12);

  // Turned 10 degrees about the vertical axis at the same centre: no baseline, 10 degrees; the depths are now
  // taken along the turned optical axis (cos 10 deg of each), so the ratio stays 0.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  f.T_c_w = SE3d(q, Eigen::Vector3d::Zero());
  m = k.MotionSince(f, *snap);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->baseline_depth_ratio, 0.0, 1e-12);
  EXPECT_NEAR(m->rotation_deg, 10.0, 1e-9);

  // Points behind the camera do not count; none left in front: unknown.
  f.T_c_w = SE3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -50));
  EXPECT_FALSE(k.MotionSince(f, *snap).has_value());
  f.T_c_w = SE3d();
  f.point_slot.assign(4, -1);  // nothing matched
  EXPECT_FALSE(k.MotionSince(f, *snap).has_value());
  // A map reset forgets the keyframe.
  f.point_slot = {p4, -1, p10, p30};
  k.MapReset();
  EXPECT_FALSE(k.MotionSince(f, *snap).has_value());
}

// Insert remembers the new keyframe's pose: the next frame's motion is measured from it.
TEST(KeyFrameInserter, InsertMovesTheOriginOfTheMotion) {
  SnapshotBuilder b(/*map_id=*/1);
  b.AddKeyFrame(1, SE3d());
  const int p = b.AddPoint(1, {0, 0, 10});
  const auto snap = b.Build();
  KeyFrameInserter k(KeyFrameDecisionOptions{});
  k.KeyFrameMade(100, 1, SE3d());
  KeyFrameIds ids;
  TrackedFrame f;
  f.index = 120;
  f.point_slot = {p};
  f.T_c_w = SE3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-1, 0, 0));
  f.weights = {1.0f};
  f.features.keypoints.resize(1);
  f.features.undistorted.resize(1);
  k.Insert(1, f, *snap, &ids);
  ASSERT_TRUE(k.MotionSince(f, *snap).has_value());
  EXPECT_NEAR(k.MotionSince(f, *snap)->baseline_depth_ratio, 0.0, 1e-12);
}

}  // namespace
}  // namespace attslam::tracking
