// New-point triangulation: PointTriangulator::Check gate by gate on two views of known points (parallax either
// side of 0.9998, behind the cameras, the reprojection chi^2 and its level scaling, the octave-ratio rule at
// its boundary), and Run on a small map: the true points created once each with the best neighbour, the
// low-baseline neighbour skipped, keypoints that have a point left alone.
#include "runtime/mapping/triangulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <vector>

#include "kernels/common/isa.h"
#include "tests/mapping/mapping_test_util.h"

namespace attslam::mapping {
namespace {

using map::KeyFrame;
using map::MapPoint;
using test_util::Centred;
using test_util::Concat;
using test_util::Range;
using test_util::Scene;

constexpr double kPi = std::numbers::pi;

// Two views (centres 0 and (0.5, 0, 0), looking down +z) of one world point each call, keypoint 0 in both.
class CheckTest : public ::testing::Test {
 protected:
  CheckTest() : triangulator_(scene_.camera(), test_util::Pyramid(), kernels::Isa::kScalar, 20) {
    kf1_.T_c_w = Centred({0, 0, 0});
    kf2_.T_c_w = Centred({0.5, 0, 0});
  }

  // Check() of world point X, its keypoints at levels l1, l2, the second one moved by `shift2` px.
  TriangulatedPoint Run(const Eigen::Vector3d& X, int l1 = 0, int l2 = 0,
                        const Eigen::Vector2d& shift2 = Eigen::Vector2d::Zero()) {
    const int w = scene_.AddPoint(X);
    kf1_.data = scene_.Observe(1, kf1_.T_c_w, {w}, {l1});
    auto d2 = scene_.Observe(2, kf2_.T_c_w, {w}, {l2});
    d2->features.undistorted[0] += shift2;
    kf2_.data = d2;
    return triangulator_.Check(TriangulationView::Of(kf1_), 0, TriangulationView::Of(kf2_), 0);
  }

  Scene scene_;
  PointTriangulator triangulator_;
  map::KeyFrame kf1_, kf2_;
};

TEST_F(CheckTest, ExactProjectionsGiveThePoint) {
  const Eigen::Vector3d X(0.3, -0.2, 4.0);
  const TriangulatedPoint t = Run(X);
  ASSERT_EQ(t.verdict, TriangulationVerdict::kOk);
  EXPECT_LT((t.p_w - X).norm(), 1e-12 * X.norm());
}

TEST_F(CheckTest, ParallaxMustExceedAcosOf09998) {
  // On the bisector x = 0.25 the parallax angle is 2 atan(0.25 / z); acos(0.9998) = 1.146 degrees.
  const double accepted_z = 0.25 / std::tan(0.6 * kPi / 180.0);   // 1.2 degrees
  const double rejected_z = 0.25 / std::tan(0.55 * kPi / 180.0);  // 1.1 degrees
  EXPECT_EQ(Run({0.25, 0.1, accepted_z}).verdict, TriangulationVerdict::kOk);
  EXPECT_EQ(Run({0.25, 0.1, rejected_z}).verdict, TriangulationVerdict::kLowParallax);
  EXPECT_EQ(Run({0.25, 0.1, 4000.0}).verdict, TriangulationVerdict::kLowParallax);
}

TEST_F(CheckTest, APointBehindBothCamerasIsRejectedAfterTheDlt) {
  // Its pixels (x/z with z < 0) are in front-looking rays that meet behind the cameras: the DLT finds the point
  // and the depth check refuses it. Parallax: rays (-0.04, -0.02, 1) and (0.06, -0.02, 1), cos 0.9995 < 0.9998.
  EXPECT_EQ(Run({0.2, 0.1, -5.0}).verdict, TriangulationVerdict::kBehindCamera);
}

TEST_F(CheckTest, ReprojectionChi2ScalesWithTheLevel) {
  // The cameras differ by an x translation, so the epipolar lines are the rows; moving the second keypoint by dy
  // px across them leaves the DLT a residual shared between the two images, about (dy / 2)^2 px^2 each.
  const Eigen::Vector3d X(0.25, 0.0, 4.0);
  EXPECT_EQ(Run(X, 0, 0, {0, 1}).verdict, TriangulationVerdict::kOk);             // ~0.25 <= 5.991
  EXPECT_EQ(Run(X, 0, 0, {0, 10}).verdict, TriangulationVerdict::kReprojection);  // ~25 > 5.991
  EXPECT_EQ(Run(X, 0, 0, {0, 6}).verdict, TriangulationVerdict::kReprojection);   // ~9 > 5.991
  EXPECT_EQ(Run(X, 3, 3, {0, 6}).verdict, TriangulationVerdict::kOk);             // ~9 <= 5.991 * 1.2^6 = 17.9
}

TEST_F(CheckTest, DistanceRatioMustMatchTheOctaveRatio) {
  // X on the bisector: d2 / d1 = 1. Accepted while 1.2^|l1 - l2| <= 1.5 * 1.2 = 1.8, i.e. |l1 - l2| <= 3.
  const Eigen::Vector3d X(0.25, 0.0, 4.0);
  EXPECT_EQ(Run(X, 0, 3).verdict, TriangulationVerdict::kOk);
  EXPECT_EQ(Run(X, 0, 4).verdict, TriangulationVerdict::kScale);
  EXPECT_EQ(Run(X, 3, 0).verdict, TriangulationVerdict::kOk);
  EXPECT_EQ(Run(X, 4, 0).verdict, TriangulationVerdict::kScale);
  EXPECT_EQ(Run(X, 5, 2).verdict, TriangulationVerdict::kOk);
}

// A map of kf1 (the new keyframe, at the origin), kf2 (0.5 m right), kf3 (0.4 m left and 0.3 m up), kf4 (4 mm
// right: too little baseline). Old world points 0 .. 29 are map points seen by kf1, kf2, kf3 (kf4 sees 0 .. 19);
// kf2 shares 10 more (30 .. 39) with kf1, so the neighbours rank kf2 (40), kf3 (30), kf4 (20). New world points
// 40 .. 69 have no map point: kf1, kf3 and kf4 see all of them, kf2 only 40 .. 54.
class RunTest : public ::testing::Test {
 protected:
  RunTest() : refresher_(kernels::Isa::kScalar, test_util::Pyramid()), map_(1) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> x(-1.5, 1.5), y(-1.0, 1.0), z(4.0, 6.0);
    for (int i = 0; i < 70; ++i) scene_.AddPoint({x(rng), y(rng), z(rng)});
    const std::vector<int> old_points = Range(0, 30), extra = Range(30, 10), fresh = Range(40, 30);
    kf1_ = Add(1, Centred({0, 0, 0}), Concat(Concat(old_points, extra), fresh));
    kf2_ = Add(2, Centred({0.5, 0, 0}), Concat(Concat(old_points, extra), Range(40, 15)));
    kf3_ = Add(3, Centred({-0.4, 0.3, 0}), Concat(old_points, fresh));
    kf4_ = Add(4, Centred({0.004, 0, 0}), Concat(Range(0, 20), fresh));
    for (int w = 0; w < 40; ++w) {
      MapPoint* p = map_.AddPoint(scene_.point(w), kf2_);
      for (KeyFrame* kf : {kf1_, kf2_, kf3_, kf4_}) {
        const int k = KeypointOf(kf, w);
        if (k >= 0) map::Map::AddObservation(p, kf, k);
      }
      refresher_.Refresh(p);
    }
    for (const auto& kf : map_.keyframes()) map::Map::UpdateConnections(kf.get());
  }

  KeyFrame* Add(map::KeyFrameId id, const SE3d& T, const std::vector<int>& world) {
    world_[id] = world;
    return map_.AddKeyFrame(scene_.Observe(id, T, world), T);
  }
  int KeypointOf(const KeyFrame* kf, int w) const {
    const std::vector<int>& v = world_.at(kf->id());
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (v[k] == w) return static_cast<int>(k);
    }
    return -1;
  }
  int Run(int neighbours, RecentPoints* recent) {
    PointTriangulator triangulator(scene_.camera(), test_util::Pyramid(), kernels::Isa::kScalar, neighbours);
    return triangulator.Run(kf1_, &refresher_, &map_, recent);
  }

  Scene scene_;
  PointRefresher refresher_;
  map::Map map_;
  std::map<map::KeyFrameId, std::vector<int>> world_;  // keypoint k of keyframe id sees world point world_[id][k]
  KeyFrame *kf1_, *kf2_, *kf3_, *kf4_;
};

TEST_F(RunTest, CreatesEachTruePointOnceWithTheFirstNeighbourThatPairsIt) {
  ASSERT_EQ(kf1_->BestCovisible(-1), (std::vector<KeyFrame*>{kf2_, kf3_, kf4_}));
  RecentPoints recent;
  EXPECT_EQ(Run(20, &recent), 30);
  ASSERT_EQ(recent.points().size(), 30u);
  for (int w = 40; w < 70; ++w) {
    const MapPoint* p = kf1_->points[KeypointOf(kf1_, w)];
    ASSERT_NE(p, nullptr) << w;
    EXPECT_LT((p->p_w - scene_.point(w)).norm(), 1e-9) << w;
    // 40 .. 54 with kf2, the first neighbour; the rest with kf3; kf4 fails the baseline gate.
    KeyFrame* partner = w < 55 ? kf2_ : kf3_;
    ASSERT_EQ(p->observations.size(), 2u);
    EXPECT_EQ(p->ObservationIndex(partner), KeypointOf(partner, w)) << w;
    EXPECT_EQ(p->reference, kf1_);
    EXPECT_EQ(p->first_keyframe, 1);
    EXPECT_EQ(p->descriptor, scene_.descriptor(w));
    EXPECT_GT(p->max_distance, 0.0);  // geometry refreshed
    EXPECT_EQ(kf4_->points[KeypointOf(kf4_, w)], nullptr);
  }
  EXPECT_EQ(map_.NumGoodPoints(), 70);  // the 40 old ones untouched, not re-triangulated
  for (int w = 0; w < 40; ++w) EXPECT_EQ(kf1_->points[KeypointOf(kf1_, w)], map_.point(w));
}

TEST_F(RunTest, OnlyTheBestNeighboursAreSearched) {
  RecentPoints recent;
  EXPECT_EQ(Run(1, &recent), 15);  // kf2 only
  for (map::MapPoint* p : recent.points()) EXPECT_GE(p->ObservationIndex(kf2_), 0);
}

TEST_F(RunTest, ALowBaselineNeighbourIsSkipped) {
  // With kf2 and kf3 gone only kf4 is left: 4 mm over a median depth of ~5 m is below 0.01.
  map_.EraseKeyFrame(kf2_);
  map_.EraseKeyFrame(kf3_);
  ASSERT_EQ(kf1_->BestCovisible(-1), (std::vector<KeyFrame*>{kf4_}));
  RecentPoints recent;
  EXPECT_EQ(Run(20, &recent), 0);
  EXPECT_TRUE(recent.points().empty());
}

}  // namespace
}  // namespace attslam::mapping
