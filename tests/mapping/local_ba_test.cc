// The bundle adjustments of mapping: the local window (free covisible keyframes in order, fixed observers, bad
// keyframes left out), the initial window, the one problem builder (cameras, fixed flags, observation order,
// information and the saliency weights the optimiser receives), the write-back (free poses only, points,
// outlier observations erased, points left with one view erased), and WindowBundleAdjuster recovering known
// poses from perturbed ones with a corrupted observation erased.
#include "runtime/mapping/local_ba.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "tests/map/map_test_util.h"
#include "tests/mapping/mapping_test_util.h"

namespace attslam::mapping {
namespace {

using map::KeyFrame;
using map::MapPoint;
using map::test_util::MapBuilder;
using test_util::Centred;
using test_util::Scene;

TEST(LocalWindow, FreeCovisibleKeyFramesThenTheFixedObserversOfTheirPoints) {
  MapBuilder m(100);
  KeyFrame* k1 = m.AddKeyFrame(1);  // the gauge
  KeyFrame* k2 = m.AddKeyFrame(2);
  KeyFrame* k3 = m.AddKeyFrame(3);
  KeyFrame* k4 = m.AddKeyFrame(4);
  KeyFrame* k6 = m.AddKeyFrame(6);
  KeyFrame* kf = m.AddKeyFrame(5);
  const auto with_k4 = m.Share({kf, k4}, 30);
  const auto with_k3 = m.Share({kf, k3}, 20);
  const auto with_k1 = m.Share({kf, k1}, 16);
  const auto k4_k2 = m.Share({k4, k2}, 12);    // k2 sees k4's points only: a fixed observer
  const auto k3_k6 = m.Share({k3, k6}, 5);     // k6 is bad: neither free nor fixed
  const auto k2_only = m.Share({k2, k6}, 40);  // not seen by the window: not in the problem
  m.UpdateAllConnections();
  k6->bad = true;  // set directly: its links stay, the guard must skip it
  ASSERT_EQ(kf->BestCovisible(-1), (std::vector<KeyFrame*>{k4, k3, k1}));

  const BaWindow w = LocalWindow(kf);
  EXPECT_EQ(w.keyframes, (std::vector<KeyFrame*>{kf, k4, k3, k1, k2}));
  EXPECT_EQ(w.num_free, 4u);
  // Points: kf's in keypoint order (k4's, k3's, k1's shares), then k4's not yet taken (shared with k2), then
  // k3's (shared with the bad k6: the point is good); k1 has nothing new.
  std::vector<MapPoint*> expected;
  for (const auto* v : {&with_k4, &with_k3, &with_k1, &k4_k2, &k3_k6})
    expected.insert(expected.end(), v->begin(), v->end());
  EXPECT_EQ(w.points, expected);
  EXPECT_TRUE(w.HasWork());
  (void)k2_only;
}

TEST(LocalWindow, NoWorkWithoutAFreeKeyFrameOrAPoint) {
  MapBuilder m(10);
  KeyFrame* gauge = m.AddKeyFrame(1);
  EXPECT_FALSE(LocalWindow(gauge).HasWork());  // only the gauge, no point
  KeyFrame* k2 = m.AddKeyFrame(2);
  m.Share({gauge, k2}, 3);
  m.UpdateAllConnections();
  EXPECT_TRUE(LocalWindow(k2).HasWork());
  BaWindow only_gauge;
  only_gauge.keyframes = {gauge, k2};
  only_gauge.num_free = 1;
  only_gauge.points = {m.map.point(0)};
  EXPECT_FALSE(only_gauge.HasWork());  // the free part is the gauge: nothing to optimise
}

TEST(InitialWindow, BothKeyFramesAndEveryGoodPointInStorageOrder) {
  MapBuilder m(10);
  KeyFrame* k1 = m.AddKeyFrame(1);
  KeyFrame* k2 = m.AddKeyFrame(2);
  const auto points = m.Share({k1, k2}, 4);
  m.map.ErasePoint(points[1]);
  const BaWindow w = InitialWindow(m.map, k1, k2);
  EXPECT_EQ(w.keyframes, (std::vector<KeyFrame*>{k1, k2}));
  EXPECT_EQ(w.num_free, 2u);  // k1 is fixed as the gauge (fixed_forever), not by its position
  EXPECT_EQ(w.points, (std::vector<MapPoint*>{points[0], points[2], points[3]}));
}

// k0 the gauge, k1, k2, k3; keypoint k of keyframe id at (k, k) px, level levels[k], weight 0.01 id + 0.1 k.
class BuilderTest : public ::testing::Test {
 protected:
  BuilderTest() : camera_(test_util::MakeCamera()), pyramid_(test_util::Pyramid()), map_(1) {
    for (map::KeyFrameId id = 0; id < 4; ++id) {
      auto data = std::make_shared<map::KeyFrameData>(*map::test_util::MakeData(id, 6, {0, 0, 1, 0, 2, 3}));
      for (int k = 0; k < 6; ++k) data->weights[k] = static_cast<float>(0.01 * id + 0.1 * k);
      const SE3d T(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * id, Eigen::Vector3d::UnitY())),
                   Eigen::Vector3d(-0.2 * id, 0.05 * id, 0.01));
      kfs_.push_back(map_.AddKeyFrame(data, T));
    }
    p0_ = map_.AddPoint({0.1, 0.2, 5.0}, kfs_[3]);
    map::Map::AddObservation(p0_, kfs_[3], 2);
    map::Map::AddObservation(p0_, kfs_[2], 0);  // k2 is not in the window: no observation
    map::Map::AddObservation(p0_, kfs_[1], 5);
    p1_ = map_.AddPoint({-0.3, 0.0, 4.0}, kfs_[0]);
    map::Map::AddObservation(p1_, kfs_[0], 1);
    map::Map::AddObservation(p1_, kfs_[3], 4);
    // Window: k3 free; the gauge k0 in the free part; k1 a fixed observer. Points in the order p1, p0.
    window_.keyframes = {kfs_[3], kfs_[0], kfs_[1]};
    window_.num_free = 2;
    window_.points = {p1_, p0_};
  }

  Camera camera_;
  frontend::ScalePyramid pyramid_;
  map::Map map_;
  std::vector<KeyFrame*> kfs_;
  MapPoint *p0_, *p1_;
  BaWindow window_;
};

TEST_F(BuilderTest, CamerasPointsAndObservationsInWindowOrder) {
  kernels::ba::Problem problem;
  problem.model = kernels::ba::CameraModel::kBal;  // overwritten
  problem.cameras.resize(7);                       // cleared first
  ObservationLinks links;
  BuildBaProblem(window_, camera_, pyramid_, &problem, &links);

  EXPECT_EQ(problem.model, kernels::ba::CameraModel::kPinhole);
  ASSERT_EQ(problem.cameras.size(), 3u);
  const bool fixed[] = {false, true, true};  // k3 free; k0 the gauge; k1 outside the free part
  for (int c = 0; c < 3; ++c) {
    const KeyFrame* kf = window_.keyframes[c];
    EXPECT_EQ(problem.cameras[c].fixed, fixed[c]) << c;
    EXPECT_EQ(problem.cameras[c].q_c_w.coeffs(), kf->T_c_w.unit_quaternion().coeffs());
    EXPECT_EQ(problem.cameras[c].t_c_w, kf->T_c_w.translation());
    EXPECT_EQ(problem.cameras[c].intrinsics[0], camera_.fx());
    EXPECT_EQ(problem.cameras[c].intrinsics[1], camera_.fy());
    EXPECT_EQ(problem.cameras[c].intrinsics[2], camera_.cx());
    EXPECT_EQ(problem.cameras[c].intrinsics[3], camera_.cy());
  }
  ASSERT_EQ(problem.points.size(), 2u);
  EXPECT_EQ(problem.points[0].p_w, p1_->p_w);
  EXPECT_EQ(problem.points[1].p_w, p0_->p_w);
  EXPECT_FALSE(problem.points[0].fixed);

  // Per point in its observation order; k2's view of p0 is dropped.
  struct Expected {
    int camera, point, keypoint, level;
    map::KeyFrameId id;
  };
  const Expected expected[] = {{1, 0, 1, 0, 0}, {0, 0, 4, 2, 3}, {0, 1, 2, 1, 3}, {2, 1, 5, 3, 1}};
  ASSERT_EQ(problem.observations.size(), 4u);
  ASSERT_EQ(links.size(), 4u);
  for (int o = 0; o < 4; ++o) {
    const kernels::ba::Observation& ob = problem.observations[o];
    const Expected& e = expected[o];
    EXPECT_EQ(ob.camera, e.camera) << o;
    EXPECT_EQ(ob.point, e.point) << o;
    EXPECT_EQ(ob.uv, Eigen::Vector2d(e.keypoint, e.keypoint)) << o;
    EXPECT_DOUBLE_EQ(ob.information, 1.0 / std::pow(1.2, 2 * e.level)) << o;        // 1 / sigma^2(level)
    EXPECT_EQ(ob.weight, static_cast<float>(0.01 * e.id + 0.1 * e.keypoint)) << o;  // KeyFrameData::weights
    EXPECT_FALSE(ob.outlier);
    EXPECT_EQ(links[o].first, window_.points[e.point]);
    EXPECT_EQ(links[o].second, window_.keyframes[e.camera]);
  }
}

TEST_F(BuilderTest, WriteBackTakesFreePosesAndPointsAndErasesOutliers) {
  kernels::ba::Problem problem;
  ObservationLinks links;
  BuildBaProblem(window_, camera_, pyramid_, &problem, &links);
  const SE3d k0_before = kfs_[0]->T_c_w, k1_before = kfs_[1]->T_c_w;
  for (kernels::ba::Camera& c : problem.cameras) c.t_c_w += Eigen::Vector3d(1, 2, 3);  // fixed ones too
  problem.cameras[0].q_c_w = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  problem.points[0].p_w = {1, 1, 1};
  problem.points[1].p_w = {2, 2, 2};
  problem.observations[0].outlier = true;  // (p1, k0): p1 keeps one view -> erased
  problem.observations[1].outlier = true;  // (p1, k3): p1 already erased -> skipped
  problem.observations[3].outlier = true;  // (p0, k1): p0 keeps k3 and k2

  WriteBack(problem, window_, links, &map_);
  EXPECT_EQ(kfs_[3]->T_c_w.translation(), problem.cameras[0].t_c_w);
  EXPECT_LT(kfs_[3]->T_c_w.unit_quaternion().angularDistance(problem.cameras[0].q_c_w), 1e-12);
  EXPECT_EQ(kfs_[0]->T_c_w.translation(), k0_before.translation());  // the gauge is not written
  EXPECT_EQ(kfs_[1]->T_c_w.translation(), k1_before.translation());  // nor a fixed observer
  EXPECT_EQ(p1_->p_w, Eigen::Vector3d(1, 1, 1));                     // written before the erasing
  EXPECT_EQ(p0_->p_w, Eigen::Vector3d(2, 2, 2));
  EXPECT_TRUE(p1_->bad);
  EXPECT_EQ(kfs_[3]->points[4], nullptr);
  EXPECT_FALSE(p0_->bad);
  EXPECT_EQ(p0_->ObservationIndex(kfs_[1]), -1);
  EXPECT_EQ(kfs_[1]->points[5], nullptr);
  EXPECT_EQ(p0_->observations.size(), 2u);
  EXPECT_EQ(map_.NumGoodPoints(), 1);
}

// A scene for a real solve: the gauge g at the origin and a fixed observer o (0.6 m right) seeing points 0 .. 9
// only (10 < 15: not covisible in kf's `ordered`, but it fixes the scale with g); free keyframes a and kf seeing
// all 80 points. The free poses and the points start perturbed; one of kf's observations is 40 px off.
class SolveTest : public ::testing::Test {
 protected:
  SolveTest() : scene_(5), map_(1) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> x(-1.5, 1.5), y(-1.0, 1.0), z(4.0, 7.0);
    for (int i = 0; i < 80; ++i) scene_.AddPoint({x(rng), y(rng), z(rng)});
    truth_ = {Centred({0, 0, 0}), Centred({0.6, 0, 0}), Centred({0.3, 0.2, 0.1}),
              SE3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.2, 1, 0).normalized())),
                   Eigen::Vector3d(-0.5, -0.1, 0.05))};
    const std::vector<int> all = test_util::Range(0, 80), first10 = test_util::Range(0, 10);
    std::vector<float> weights(80);
    for (int k = 0; k < 80; ++k) weights[k] = 0.5f + 0.005f * static_cast<float>(k);  // a saliency-like map
    const std::vector<std::vector<int>> sees = {all, first10, all, all};
    for (int i = 0; i < 4; ++i) {
      auto data = scene_.Observe(i + 1, truth_[i], sees[i], {}, i == 3 ? weights : std::vector<float>{});
      if (i == 3) data->features.undistorted[kCorrupted] += Eigen::Vector2d(40, -25);
      SE3d start = truth_[i];
      if (i >= 2)
        start = SE3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())),
                     Eigen::Vector3d(0.02, -0.01, 0.03)) *
                truth_[i];
      kfs_.push_back(map_.AddKeyFrame(data, start));
    }
    std::normal_distribution<double> noise(0.0, 0.01);
    for (int w = 0; w < 80; ++w) {
      MapPoint* p = map_.AddPoint(scene_.point(w) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)), kfs_[3]);
      for (int i = 0; i < 4; ++i) {
        if (i != 1 || w < 10) map::Map::AddObservation(p, kfs_[i], w);
      }
    }
    for (const auto& kf : map_.keyframes()) map::Map::UpdateConnections(kf.get());
  }

  static constexpr int kCorrupted = 5;  // seen by g, o, a and kf: the two fixed views pin it
  Scene scene_;
  map::Map map_;
  std::vector<SE3d> truth_;
  std::vector<KeyFrame*> kfs_;  // g, o, a, kf
};

TEST_F(SolveTest, TheWindowIsTheGaugeAndTheFreeKeyFramesWithTheObserverFixed) {
  const BaWindow w = LocalWindow(kfs_[3]);
  EXPECT_EQ(w.keyframes, (std::vector<KeyFrame*>{kfs_[3], kfs_[0], kfs_[2], kfs_[1]}));
  EXPECT_EQ(w.num_free, 3u);
  EXPECT_EQ(w.points.size(), 80u);
}

TEST_F(SolveTest, TheOptimiserReceivesTheKeyFramesWeights) {
  WindowBundleAdjuster ba(scene_.camera(), test_util::Pyramid());
  const BaWindow w = LocalWindow(kfs_[3]);
  ba.Build(w);
  // Observation order: per point, in its observation order g, (o), a, kf; camera indices of the window.
  const int camera_of[] = {1, 3, 2, 0};
  std::size_t o = 0;
  for (int j = 0; j < 80; ++j) {
    for (int i = 0; i < 4; ++i) {
      if (i == 1 && j >= 10) continue;
      ASSERT_LT(o, ba.problem().observations.size());
      const kernels::ba::Observation& ob = ba.problem().observations[o++];
      EXPECT_EQ(ob.camera, camera_of[i]);
      EXPECT_EQ(ob.point, j);
      EXPECT_EQ(ob.weight, i == 3 ? 0.5f + 0.005f * static_cast<float>(j) : 1.0f) << "point " << j << " view " << i;
    }
  }
  EXPECT_EQ(o, ba.problem().observations.size());
  // Solving leaves the weights as the optimiser received them.
  ASSERT_TRUE(ba.Solve(kernels::ba::LocalBaOptions{}, nullptr).ok());
  EXPECT_EQ(ba.problem().observations[3].weight, 0.5f);
}

TEST_F(SolveTest, RecoversTheTruePosesAndErasesTheCorruptedObservation) {
  WindowBundleAdjuster ba(scene_.camera(), test_util::Pyramid());
  const BaWindow w = LocalWindow(kfs_[3]);
  ba.Build(w);
  const Result<kernels::ba::LocalBaSummary> s = ba.Solve(kernels::ba::LocalBaOptions{}, nullptr);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->second_stage, kernels::ba::SecondStage::kRan);
  EXPECT_EQ(s->outliers_final, 1);
  ba.WriteBack(w, &map_);
  for (int i : {2, 3}) {
    const SE3d& T = kfs_[i]->T_c_w;
    EXPECT_LT((T.inverse().translation() - truth_[i].inverse().translation()).norm(), 1e-6) << i;
    EXPECT_LT(T.unit_quaternion().angularDistance(truth_[i].unit_quaternion()), 1e-6) << i;
  }
  EXPECT_EQ(kfs_[0]->T_c_w.translation(), truth_[0].translation());
  EXPECT_EQ(kfs_[1]->T_c_w.translation(), truth_[1].translation());
  for (int w_i = 0; w_i < 80; ++w_i) EXPECT_LT((map_.point(w_i)->p_w - scene_.point(w_i)).norm(), 1e-5) << w_i;
  // The corrupted view is gone; the point keeps its other views.
  const MapPoint* corrupted = map_.point(kCorrupted);
  ASSERT_NE(corrupted, nullptr);
  EXPECT_EQ(corrupted->ObservationIndex(kfs_[3]), -1);
  EXPECT_EQ(kfs_[3]->points[kCorrupted], nullptr);
  EXPECT_EQ(corrupted->observations.size(), 3u);
}

TEST_F(SolveTest, ARaisedInterruptStopsTheScheduleAfterTheFirstStage) {
  WindowBundleAdjuster ba(scene_.camera(), test_util::Pyramid());
  ba.Build(LocalWindow(kfs_[3]));
  const std::atomic<bool> raised{true};
  const Result<kernels::ba::LocalBaSummary> s = ba.Solve(kernels::ba::LocalBaOptions{}, &raised);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->second_stage, kernels::ba::SecondStage::kInterrupted);
  EXPECT_GT(s->first.iterations, 0);
}

}  // namespace
}  // namespace attslam::mapping
