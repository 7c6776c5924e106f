// FinalPoseSolver (mapping/final_poses.h): a culled keyframe's final pose is solved against where its points are at
// the end, following merges, and falls back to the parent chain when too few of them are left.
#include "runtime/mapping/final_poses.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "runtime/map/map_types.h"

namespace attslam::mapping {
namespace {

constexpr std::array<double, 4> kIntrinsics{450.0, 450.0, 376.0, 240.0};

Eigen::Vector2d Project(const SE3d& T_c_w, const Eigen::Vector3d& p_w) {
  const Eigen::Vector3d p = T_c_w * p_w;
  return {kIntrinsics[0] * p.x() / p.z() + kIntrinsics[2], kIntrinsics[1] * p.y() / p.z() + kIntrinsics[3]};
}

// Three keyframes (the gauge, a parent and the one to cull) seeing the same `n` points, exactly projected, at
// keypoints 0 .. n-1; keypoints n .. 2n-1 repeat them, free for twins.
struct Scene {
  map::Map map{1};
  std::vector<map::KeyFrame*> kfs;
  std::vector<map::MapPoint*> points;
};

std::unique_ptr<Scene> MakeScene(int n) {
  auto s = std::make_unique<Scene>();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-2.0, 2.0), z(4.0, 8.0);
  std::vector<Eigen::Vector3d> p_w;
  for (int i = 0; i < n; ++i) p_w.emplace_back(xy(rng), xy(rng), z(rng));
  const std::vector<SE3d> poses = {SE3d(), SE3d(ExpSO3(Eigen::Vector3d(0, 0.02, 0)), Eigen::Vector3d(-0.2, 0, 0)),
                                   SE3d(ExpSO3(Eigen::Vector3d(0.01, 0.04, 0)), Eigen::Vector3d(-0.4, 0.05, 0))};
  for (std::size_t k = 0; k < poses.size(); ++k) {
    auto data = std::make_shared<map::KeyFrameData>();
    data->id = static_cast<map::KeyFrameId>(k);
    data->frame_index = static_cast<std::int64_t>(10 * k);
    for (int copy = 0; copy < 2; ++copy) {
      for (const Eigen::Vector3d& p : p_w) {
        const Eigen::Vector2d uv = Project(poses[k], p);
        kernels::orb::Keypoint kp;
        kp.x = static_cast<float>(uv.x());
        kp.y = static_cast<float>(uv.y());
        data->features.keypoints.push_back(kp);
        data->features.undistorted.push_back(uv);
        data->features.descriptors.insert(data->features.descriptors.end(), 32, 0);
      }
    }
    data->weights.assign(2 * p_w.size(), 1.0f);
    s->kfs.push_back(s->map.AddKeyFrame(data, poses[k]));
  }
  for (std::size_t i = 0; i < p_w.size(); ++i) {
    map::MapPoint* p = s->map.AddPoint(p_w[i], s->kfs[0]);
    for (map::KeyFrame* kf : s->kfs) map::Map::AddObservation(p, kf, static_cast<int>(i));
    s->points.push_back(p);
  }
  for (map::KeyFrame* kf : s->kfs) map::Map::UpdateConnections(kf);
  return s;
}

double PoseError(const SE3d& a, const SE3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

TEST(FinalPoseSolver, ACulledKeyFrameIsSolvedAgainstWhereItsPointsEndUp) {
  std::unique_ptr<Scene> s = MakeScene(60);
  map::KeyFrame* culled = s->kfs[2];
  const SE3d at_erase = culled->T_c_w;
  s->map.EraseKeyFrame(culled);
  ASSERT_TRUE(culled->bad);
  ASSERT_EQ(culled->points_at_erase.size(), 60u);
  // Mapping then moves the points (not the keyframes left): the chain keeps the pose of the moment of erasing.
  const SE3d S(ExpSO3(Eigen::Vector3d(0, 0.05, 0.01)), Eigen::Vector3d(0.1, -0.05, 0.2));
  for (map::MapPoint* p : s->points) p->p_w = S * p->p_w;
  FinalPoseSolver solver(kIntrinsics, frontend::ScalePyramid::Make(8, 1.2));
  EXPECT_LT(PoseError(culled->FinalPose(), at_erase), 1e-12);
  EXPECT_LT(PoseError(solver.FinalPose(*culled), at_erase * S.inverse()), 1e-6);
  // A good keyframe's final pose is its own.
  EXPECT_EQ(PoseError(solver.FinalPose(*s->kfs[1]), s->kfs[1]->T_c_w), 0.0);
}

TEST(FinalPoseSolver, MergedPointsAreFollowedAndTooFewPointsLeaveTheChain) {
  std::unique_ptr<Scene> s = MakeScene(40);
  map::KeyFrame* culled = s->kfs[2];
  const SE3d at_erase = culled->T_c_w;
  s->map.EraseKeyFrame(culled);
  // Fusion merges half of the culled keyframe's points into twins (as many views: the first argument is kept).
  std::vector<map::MapPoint*> live(s->points.begin() + 20, s->points.end());
  for (int i = 0; i < 20; ++i) {
    map::MapPoint* twin = s->map.AddPoint(s->points[i]->p_w, s->kfs[0]);
    map::Map::AddObservation(twin, s->kfs[0], 40 + i);
    map::Map::AddObservation(twin, s->kfs[1], 40 + i);
    ASSERT_EQ(s->map.Merge(twin, s->points[i]), twin);
    ASSERT_EQ(s->points[i]->replaced_by, twin);
    live.push_back(twin);
  }
  // Mapping moves the good points only: without following the merges 20 points would be left, too few to solve.
  const SE3d S(ExpSO3(Eigen::Vector3d(0.03, 0, 0)), Eigen::Vector3d(0, 0.1, 0));
  for (map::MapPoint* p : live) p->p_w = S * p->p_w;
  FinalPoseSolver solver(kIntrinsics, frontend::ScalePyramid::Make(8, 1.2));
  EXPECT_LT(PoseError(solver.FinalPose(*culled), at_erase * S.inverse()), 1e-6);
  // Fewer than kMinSettlingPoints left: the parent chain's pose.
  for (int i = 0; i < 40 - kMinSettlingPoints + 1; ++i) s->map.ErasePoint(live[static_cast<std::size_t>(i)]);
  EXPECT_LT(PoseError(solver.FinalPose(*culled), culled->FinalPose()), 1e-12);
}

}  // namespace
}  // namespace attslam::mapping
