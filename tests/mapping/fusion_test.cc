// Fusion: the 20 + 5 target set, the projection gate of a point into a keyframe (depth, image bounds, scale
// range, viewing angle, predicted level and radius), Fuse's merge-or-add, and FuseWithNeighbours on a map with
// duplicated points.
#include "runtime/mapping/fusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <vector>

#include "kernels/common/isa.h"
#include "tests/map/map_test_util.h"
#include "tests/mapping/mapping_test_util.h"

namespace attslam::mapping {
namespace {

using map::KeyFrame;
using map::MapPoint;
using test_util::Centred;
using test_util::Range;
using test_util::Scene;

PointFuser MakeFuser(const Camera& camera, int neighbours = 20, int second = 5) {
  return PointFuser(camera, test_util::Pyramid(), kernels::Isa::kScalar, neighbours, second);
}

TEST(FusionTargets, BestNeighboursThenTheirBestEachOnceWithoutKfAndBadOnes) {
  map::test_util::MapBuilder m(400);
  KeyFrame* kf = m.AddKeyFrame(1);
  KeyFrame* a = m.AddKeyFrame(2);
  KeyFrame* b = m.AddKeyFrame(3);
  KeyFrame* c = m.AddKeyFrame(4);
  KeyFrame* d = m.AddKeyFrame(5);
  KeyFrame* e = m.AddKeyFrame(6);
  KeyFrame* f = m.AddKeyFrame(7);
  KeyFrame* g = m.AddKeyFrame(8);
  m.Share({kf, a}, 40);
  m.Share({kf, b}, 30);
  m.Share({kf, c}, 20);  // third: beyond 2 neighbours
  m.Share({a, d}, 50);   // a's best two: d (50), kf (40)
  m.Share({a, e}, 16);
  m.Share({b, f}, 45);  // b's best two: f (45), kf (30); then g (20) is beyond
  m.Share({b, g}, 20);
  m.Share({a, b}, 10);
  m.UpdateAllConnections();
  const Camera camera = test_util::MakeCamera();
  EXPECT_EQ(MakeFuser(camera, 2, 2).Targets(kf), (std::vector<KeyFrame*>{a, b, d, f}));
  EXPECT_EQ(MakeFuser(camera, 3, 1).Targets(kf), (std::vector<KeyFrame*>{a, b, c, d, f}));  // c's best is kf
  EXPECT_EQ(MakeFuser(camera, 2, 3).Targets(kf),
            (std::vector<KeyFrame*>{a, b, d, e, f, g}));  // a: d, kf, e; b: f, kf, g
  d->bad = true;                                          // a culled keyframe whose edges have not been dropped yet
  EXPECT_EQ(MakeFuser(camera, 2, 2).Targets(kf), (std::vector<KeyFrame*>{a, b, f}));
}

// One point at p_w = (0.5, 0.2, 4) seen from a camera at the origin, with a hand-set normal and scale range.
class ProjectTest : public ::testing::Test {
 protected:
  ProjectTest() : camera_(test_util::MakeCamera()), fuser_(MakeFuser(camera_)) {
    point_.p_w = Eigen::Vector3d(0.5, 0.2, 4.0);
    distance_ = point_.p_w.norm();
    point_.normal = point_.p_w / distance_;
    point_.max_distance = 6.0;
    point_.min_distance = 6.0 / std::pow(1.2, 7);
    point_.descriptor.fill(7);
  }
  std::optional<matching::FuseCandidate> Project(const SE3d& T = SE3d()) const {
    return fuser_.Project(point_, T, T.inverse().translation(), bounds_);
  }

  Camera camera_;
  PointFuser fuser_;
  MapPoint point_;
  double distance_ = 0;
  ImageBounds bounds_ = test_util::kBounds;
};

TEST_F(ProjectTest, ACandidateAtTheProjectionWithThePredictedLevelAndRadius) {
  const std::optional<matching::FuseCandidate> c = Project();
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->uv, Eigen::Vector2d(camera_.fx() * 0.5 / 4.0 + camera_.cx(), camera_.fy() * 0.2 / 4.0 + camera_.cy()));
  EXPECT_EQ(c->p_c, point_.p_w);
  // ceil(log(6 / 4.0361) / log 1.2) = ceil(2.17) = 3; radius 3 * 1.2^3.
  EXPECT_EQ(c->predicted_level, 3);
  EXPECT_NEAR(c->radius, 3.0 * 1.728, 1e-12);
  EXPECT_EQ(c->descriptor, point_.descriptor.data());
}

TEST_F(ProjectTest, BehindTheCameraOrOutsideTheHalfOpenBoundsIsNoCandidate) {
  EXPECT_FALSE(Project(Centred({0, 0, 5})).has_value());  // z = -1
  const Eigen::Vector2d uv = Project()->uv;
  bounds_.min_x = uv.x();  // [min, max): the lower edge is in
  EXPECT_TRUE(Project().has_value());
  bounds_ = test_util::kBounds;
  bounds_.max_x = uv.x();  // the upper edge is out
  EXPECT_FALSE(Project().has_value());
  bounds_ = test_util::kBounds;
  bounds_.max_y = uv.y();
  EXPECT_FALSE(Project().has_value());
}

TEST_F(ProjectTest, TheDistanceMustBeWithinTheWidenedScaleRange) {
  point_.max_distance = distance_ / 1.2 * 1.001;  // 1.2 max just above the distance: in, level 0
  ASSERT_TRUE(Project().has_value());
  EXPECT_EQ(Project()->predicted_level, 0);
  point_.max_distance = distance_ / 1.2 * 0.999;
  EXPECT_FALSE(Project().has_value());
  point_.max_distance = 6.0;
  point_.min_distance = distance_ / 0.8 * 0.999;  // 0.8 min just below: in
  EXPECT_TRUE(Project().has_value());
  point_.min_distance = distance_ / 0.8 * 1.001;
  EXPECT_FALSE(Project().has_value());
}

TEST_F(ProjectTest, TheViewMustBeWithin60DegreesOfTheNormal) {
  // Rotate the normal about an axis orthogonal to the ray: cos 59 degrees > 0.5 passes, cos 61 does not.
  const Eigen::Vector3d axis = point_.p_w.cross(Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d ray = point_.p_w / distance_;
  for (const auto& [degrees, passes] : {std::pair{59.0, true}, std::pair{61.0, false}}) {
    point_.normal = Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, axis) * ray;
    EXPECT_EQ(Project().has_value(), passes) << degrees;
  }
}

// Five keyframes 10 cm apart along x, all seeing world points 0 .. 29 (a 6 x 5 grid at 4 to 4.2 m, ~45 px apart
// in the images) with keypoint k at world point k. The target of Fuse is keyframe 0.
class FuseTest : public ::testing::Test {
 protected:
  FuseTest() : fuser_(MakeFuser(scene_.camera())), refresher_(kernels::Isa::kScalar, test_util::Pyramid()), map_(1) {
    for (int w = 0; w < 30; ++w) scene_.AddPoint({-1.0 + 0.4 * (w % 6), -0.6 + 0.3 * (w / 6), 4.0 + 0.1 * (w % 3)});
    for (int id = 1; id <= 5; ++id) {
      const SE3d T = Centred({0.1 * (id - 1), 0, 0});
      kfs_.push_back(map_.AddKeyFrame(scene_.Observe(id, T, Range(0, 30)), T));
    }
  }
  // A point at world point w observed by kfs_[i] at keypoint w for each i in `views` (created by the first),
  // with its descriptor and geometry refreshed from those views.
  MapPoint* Point(int w, const std::vector<int>& views) {
    MapPoint* p = map_.AddPoint(scene_.point(w), kfs_[views.front()]);
    for (int i : views) map::Map::AddObservation(p, kfs_[i], w);
    refresher_.Refresh(p);
    return p;
  }

  Scene scene_;
  PointFuser fuser_;
  PointRefresher refresher_;
  map::Map map_;
  std::vector<KeyFrame*> kfs_;
};

TEST_F(FuseTest, MergesWithTheTargetsPointOrAddsTheObservation) {
  KeyFrame* target = kfs_[0];
  MapPoint* existing = Point(0, {0, 1});      // the target's point at keypoint 0, two views
  MapPoint* duplicate = Point(0, {2, 3, 4});  // the same world point seen elsewhere, three views
  MapPoint* unseen = Point(1, {1, 2});        // the target's keypoint 1 has no point
  MapPoint* already = Point(2, {0, 3});       // observed by the target: skipped
  MapPoint* wrong = Point(3, {1, 2});
  wrong->descriptor = scene_.descriptor(4);  // ~128 bits from keypoint 3's: no match
  MapPoint* bad = Point(4, {2, 3});
  map_.ErasePoint(bad);

  EXPECT_EQ(fuser_.Fuse(target, {duplicate, unseen, already, wrong, bad, nullptr}, &map_), 2);
  // Merge keeps the point with more observations (3 against 2); the other's views move to it.
  EXPECT_TRUE(existing->bad);
  EXPECT_FALSE(duplicate->bad);
  EXPECT_EQ(target->points[0], duplicate);
  EXPECT_EQ(kfs_[1]->points[0], duplicate);
  EXPECT_EQ(duplicate->observations.size(), 5u);
  // No point at the keypoint: the observation is added.
  EXPECT_EQ(target->points[1], unseen);
  EXPECT_EQ(unseen->ObservationIndex(target), 1);
  EXPECT_EQ(already->observations.size(), 2u);
  EXPECT_EQ(target->points[3], nullptr);
  EXPECT_EQ(wrong->observations.size(), 2u);
}

TEST_F(FuseTest, FuseWithNeighboursMergesDuplicatesIntoTheTargetsAndAddsTheirPointsToKf) {
  // kf = keyframe 0. P_w (w < 20): seen by 0, 1, 2. A_w (20 .. 24): kf's copies, seen by 0, 2; B_w: keyframe
  // 1's copies of the same world points, seen by 1, 3. C_w (25 .. 27): seen by 1, 3 only.
  // Edges of kf: 2 (25), 1 (20); keyframe 1 - 3 share 8 < 15, so the targets are [2, 1].
  KeyFrame* kf = kfs_[0];
  std::vector<MapPoint*> A, B, C;
  for (int w = 0; w < 20; ++w) Point(w, {0, 1, 2});
  for (int w = 20; w < 25; ++w) A.push_back(Point(w, {0, 2}));
  for (int w = 20; w < 25; ++w) B.push_back(Point(w, {1, 3}));
  for (int w = 25; w < 28; ++w) C.push_back(Point(w, {1, 3}));
  for (KeyFrame* k : kfs_) map::Map::UpdateConnections(k);
  ASSERT_EQ(fuser_.Targets(kf), (std::vector<KeyFrame*>{kfs_[2], kfs_[1]}));

  // Into 2: every kf point is seen there already. Into 1: each A_w meets B_w at keypoint w, 2 views each, so
  // the existing B_w is kept and takes A_w's views (5 fused). Then the targets' points into kf: the P and B are
  // seen by kf now; each C_w lands on kf's empty keypoint w (3 fused).
  EXPECT_EQ(fuser_.FuseWithNeighbours(kf, &refresher_, &map_), 8);
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(A[i]->bad);
    EXPECT_EQ(kf->points[20 + i], B[i]);
    EXPECT_EQ(kfs_[2]->points[20 + i], B[i]);
    EXPECT_EQ(B[i]->observations.size(), 4u);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(kf->points[25 + i], C[i]);
    EXPECT_EQ(C[i]->observations.size(), 3u);
  }
  // kf's edges recomputed: with 1: 20 + 5 + 3, with 2: 20 + 5, with 3: 5 + 3 (and the reverse edges).
  EXPECT_EQ(map::test_util::ConnectionsById(kf), (std::map<map::KeyFrameId, int>{{2, 28}, {3, 25}, {4, 8}}));
  EXPECT_EQ(kfs_[3]->connections.at(kf), 8);
  // Refreshed: C_w's normal now averages three views (keyframes 1, 3 and kf), not the two it was made with.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (double x : {0.1, 0.3, 0.0}) normal += (scene_.point(25) - Eigen::Vector3d(x, 0, 0)).normalized();
  EXPECT_NEAR((C[0]->normal - normal.normalized()).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace attslam::mapping
