// LocalMapper, the composition: each message type reaches its handler (std::visit), the initial map is bundle
// adjusted and scaled to median depth 1 or refused below 100 points, keyframes are inserted and triangulated
// from, the full step (fusion, BA, culling) waits while another keyframe is pending, and a reset keeps the old
// map's keyframes for the output.
#include "runtime/mapping/local_mapper.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <vector>

#include "tests/mapping/mapping_test_util.h"

namespace attslam::mapping {
namespace {

using test_util::Centred;
using test_util::Concat;
using test_util::Range;

// World points 0 .. 149 seen by kf1 (origin) and kf2 (0.3 m right), which the initial map triangulates; 150 ..
// 179 seen by kf2 and the later keyframes only, to be triangulated by mapping.
class LocalMapperTest : public ::testing::Test {
 protected:
  LocalMapperTest() : scene_(4) {
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> x(-1.5, 1.5), y(-1.0, 1.0), z(3.0, 6.0);
    for (int i = 0; i < 180; ++i) scene_.AddPoint({x(rng), y(rng), z(rng)});
    std::vector<double> depths;
    for (int i = 0; i < 150; ++i) depths.push_back(scene_.point(i).z());
    std::nth_element(depths.begin(), depths.begin() + 75, depths.end());
    median_depth_ = depths[75];
    mapper_ = std::make_unique<LocalMapper>(
        LocalMapperOptions{}, scene_.camera(), test_util::Pyramid(), kernels::Isa::kScalar,
        [this](std::shared_ptr<const map::LocalMapSnapshot> s) { published_.push_back(std::move(s)); }, &interrupt_);
  }

  map::InitialMapMessage Initial(int map_id, int points) const {
    map::InitialMapMessage m;
    m.map_id = map_id;
    m.kf1 = scene_.Observe(1, Centred({0, 0, 0}), Range(0, 150));
    m.kf2 = scene_.Observe(2, Centred({0.3, 0, 0}), Range(0, 180));
    m.T_c2_w = Centred({0.3, 0, 0});
    for (int i = 0; i < points; ++i) {
      m.points_w.push_back(scene_.point(i));
      m.keypoints.emplace_back(i, i);
    }
    return m;
  }

  // A keyframe at centre c (metres of the scene) seeing every world point at keypoint w, matched by tracking to
  // the initial points (ids 0 .. 149), in the scaled map's frame.
  map::NewKeyFrameMessage KeyFrame(map::KeyFrameId id, const Eigen::Vector3d& c, int map_id = 1) const {
    map::NewKeyFrameMessage m;
    m.map_id = map_id;
    m.data = scene_.Observe(id, Centred(c), Range(0, 180));
    m.T_c_w = Centred(c / median_depth_);
    m.point_ids.assign(180, map::kNoId);
    for (int i = 0; i < 150; ++i) m.point_ids[i] = i;
    return m;
  }

  test_util::Scene scene_;
  double median_depth_ = 0;
  pipeline::InterruptFlag interrupt_;
  std::vector<std::shared_ptr<const map::LocalMapSnapshot>> published_;
  std::unique_ptr<LocalMapper> mapper_;
};

TEST_F(LocalMapperTest, AnInitialMapIsAdjustedScaledToMedianDepthOneAndPublished) {
  mapper_->Process(Initial(1, 150), false);
  ASSERT_EQ(published_.size(), 1u);
  EXPECT_EQ(published_[0]->version, 1u);
  EXPECT_EQ(published_[0]->map_id, 1);
  EXPECT_EQ(published_[0]->map_points, 150);
  const MappingStats& s = mapper_->stats();
  EXPECT_EQ(s.initial_maps, 1);
  EXPECT_EQ(s.failed_initial_maps, 0);
  EXPECT_EQ(s.keyframes_inserted, 2);
  EXPECT_EQ(s.points_created, 150);
  EXPECT_EQ(mapper_->map_points(), 150);
  const std::vector<KeyFrameRecord> kfs = mapper_->KeyFrames();
  ASSERT_EQ(kfs.size(), 2u);
  EXPECT_EQ(kfs[0].id, 1);
  EXPECT_EQ(kfs[1].id, 2);
  EXPECT_EQ(kfs[1].frame_index, 20);
  EXPECT_EQ(kfs[0].T_c_w.matrix(), Eigen::Matrix4d::Identity());  // the gauge
  // Exact observations: the BA starts at its minimum, so only the scale changes: the centre 0.3 / median.
  EXPECT_LT((kfs[1].T_c_w.inverse().translation() - Eigen::Vector3d(0.3 / median_depth_, 0, 0)).norm(), 1e-9);
  // kf1's median depth is now 1: the snapshot's points are the world points over the median depth.
  ASSERT_EQ(published_[0]->points.size(), 150u);
  for (const map::SnapshotPoint& p : published_[0]->points) {
    EXPECT_LT((p.p_w - scene_.point(static_cast<int>(p.id)) / median_depth_).norm(), 1e-9) << p.id;
    EXPECT_EQ(p.num_observations, 2);
  }
}

TEST_F(LocalMapperTest, TooFewPointsRefuseTheMapAndARetryOnTheSameIdStartsAfresh) {
  mapper_->Process(Initial(1, 99), false);
  ASSERT_EQ(published_.size(), 1u);
  EXPECT_TRUE(published_[0]->keyframes.empty());
  EXPECT_EQ(published_[0]->map_id, 1);
  EXPECT_EQ(mapper_->stats().failed_initial_maps, 1);
  EXPECT_EQ(mapper_->stats().keyframes_inserted, 0);
  EXPECT_TRUE(mapper_->KeyFrames().empty());
  EXPECT_EQ(mapper_->map_points(), 0);
  // A keyframe for the refused map is dropped.
  mapper_->Process(KeyFrame(3, {0.6, 0, 0}), false);
  EXPECT_EQ(published_.size(), 1u);

  mapper_->Process(Initial(1, 150), false);
  EXPECT_EQ(mapper_->stats().initial_maps, 2);
  EXPECT_EQ(mapper_->KeyFrames().size(), 2u);
  EXPECT_EQ(published_.back()->version, 2u);
}

TEST_F(LocalMapperTest, KeyFramesAreInsertedAndTriangulatedFromTheFullStepWaitsWhileOneIsPending) {
  mapper_->Process(Initial(1, 150), false);
  mapper_->Process(KeyFrame(3, {0.6, 0.05, 0}), /*more_pending=*/true);
  MappingStats s = mapper_->stats();
  EXPECT_EQ(s.keyframes_inserted, 3);
  EXPECT_EQ(s.points_created, 150 + 30);  // world points 150 .. 179 with kf2
  EXPECT_EQ(s.local_ba_runs, 0);          // pending: no fusion, no BA, no culling
  EXPECT_EQ(s.points_fused, 0);
  ASSERT_EQ(published_.size(), 2u);
  EXPECT_EQ(published_[1]->map_points, 180);

  interrupt_.Raise();  // a request from before this keyframe: cleared before its BA starts
  mapper_->Process(KeyFrame(4, {0.9, -0.05, 0.05}), false);
  s = mapper_->stats();
  EXPECT_EQ(s.keyframes_inserted, 4);
  EXPECT_EQ(s.local_ba_runs, 1);
  EXPECT_EQ(s.local_ba_interrupted, 0);
  EXPECT_FALSE(interrupt_.raised());
  // kf4's fusion added its views of the 30 new points (seen by kf2 and kf3). Culling: kf2 and kf3 have 150 of
  // 180 points seen by 3 others (83 %, not above 90 %).
  EXPECT_EQ(s.points_fused, 30);
  EXPECT_EQ(s.keyframes_culled, 0);
  EXPECT_EQ(mapper_->map_points(), 180);
  EXPECT_EQ(published_.size(), 3u);
  EXPECT_GE(published_.back()->reference_slot, 0);
}

TEST_F(LocalMapperTest, AResetKeepsTheOldMapForTheOutputAndEndOfStreamDoesNothing) {
  mapper_->Process(Initial(1, 150), false);
  mapper_->Process(map::ResetMessage{2}, false);
  EXPECT_EQ(mapper_->map_points(), 0);
  const std::vector<KeyFrameRecord> kfs = mapper_->KeyFrames();
  ASSERT_EQ(kfs.size(), 2u);
  EXPECT_EQ(kfs[0].map_id, 1);
  // Keyframes of the old map are dropped now.
  mapper_->Process(KeyFrame(3, {0.6, 0, 0}, /*map_id=*/1), false);
  EXPECT_EQ(mapper_->stats().keyframes_inserted, 2);
  const std::size_t published = published_.size();
  mapper_->Process(map::EndOfStreamMessage{}, false);
  EXPECT_EQ(published_.size(), published);
  EXPECT_EQ(mapper_->KeyFrames().size(), 2u);
}

}  // namespace
}  // namespace attslam::mapping
