// PointRefresher (the most distinctive descriptor and the point geometry) and MedianDepth, on hand-built points
// with hand-computed expectations.
#include "runtime/mapping/point_refresh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/common/isa.h"
#include "tests/map/map_test_util.h"

namespace attslam::mapping {
namespace {

using map::KeyFrame;
using map::MapPoint;
using map::test_util::MapBuilder;

// Keyframe data with one keypoint per descriptor, keypoint i at level levels[i].
std::shared_ptr<const map::KeyFrameData> DataWith(map::KeyFrameId id,
                                                  const std::vector<std::array<std::uint8_t, 32>>& d,
                                                  const std::vector<int>& levels) {
  auto data = std::make_shared<map::KeyFrameData>(*map::test_util::MakeData(id, static_cast<int>(d.size()), levels));
  data->features.descriptors.clear();
  for (const auto& row : d) data->features.descriptors.insert(data->features.descriptors.end(), row.begin(), row.end());
  return data;
}

std::array<std::uint8_t, 32> BitsSet(int n) {  // the first n bits set, the rest clear
  std::array<std::uint8_t, 32> d{};
  for (int b = 0; b < n; ++b) d[b / 8] |= static_cast<std::uint8_t>(1u << (b % 8));
  return d;
}

TEST(PointRefresher, TheDescriptorIsTheObservationWithTheLeastMedianDistance) {
  // Descriptors with the first 0, 10, 20 and 15 bits set: d(a, b) = |a - b| bits. Each row with its
  // self-distance, sorted, and its median (index (4 - 1) / 2 = 1):
  //   0: 0 10 15 20 -> 10;   10: 0 5 10 10 -> 5;   20: 0 5 10 20 -> 5;   15: 0 5 5 15 -> 5.
  // The least median is 5, first reached by observation 1 (ties keep the first).
  map::Map m(1);
  const std::vector<std::array<std::uint8_t, 32>> rows = {BitsSet(0), BitsSet(10), BitsSet(20), BitsSet(15)};
  std::vector<KeyFrame*> kfs;
  for (int i = 0; i < 4; ++i) {
    kfs.push_back(m.AddKeyFrame(DataWith(i + 1, {rows[i]}, {0}), map::test_util::PoseWithCentre({i * 0.1, 0, 0})));
  }
  MapPoint* p = m.AddPoint({0, 0, 5}, kfs[0]);
  for (KeyFrame* kf : kfs) map::Map::AddObservation(p, kf, 0);
  PointRefresher refresher(kernels::Isa::kScalar, frontend::ScalePyramid::Make(8, 1.2));
  refresher.UpdateDescriptor(p);
  EXPECT_EQ(p->descriptor, rows[1]);

  // With two observations every median is the self-distance: the first observation's descriptor.
  MapPoint* q = m.AddPoint({0, 0, 5}, kfs[2]);
  map::Map::AddObservation(q, kfs[2], 0);
  map::Map::AddObservation(q, kfs[3], 0);
  refresher.UpdateDescriptor(q);
  EXPECT_EQ(q->descriptor, rows[2]);
}

TEST(PointRefresher, RefreshAlsoSetsTheNormalAndTheScaleRange) {
  // Point at (0, 0, 4) seen from (0, 0, 0) and (3, 0, 0): unit rays (0, 0, 1) and (-0.6, 0, 0.8); their sum
  // (-0.6, 0, 1.8) normalised is (-1, 0, 3) / sqrt(10). The reference (creator) is keyframe 1 at distance 4,
  // keypoint level 2: max_distance = 4 * 1.2^2 = 5.76, min_distance = 5.76 / 1.2^7.
  map::Map m(1);
  KeyFrame* k1 = m.AddKeyFrame(map::test_util::MakeData(1, 3, {0, 0, 2}), map::test_util::PoseWithCentre({0, 0, 0}));
  KeyFrame* k2 = m.AddKeyFrame(map::test_util::MakeData(2, 3), map::test_util::PoseWithCentre({3, 0, 0}));
  MapPoint* p = m.AddPoint({0, 0, 4}, k1);
  map::Map::AddObservation(p, k1, 2);
  map::Map::AddObservation(p, k2, 1);
  PointRefresher refresher(kernels::Isa::kScalar, frontend::ScalePyramid::Make(8, 1.2));
  refresher.Refresh(p);
  const Eigen::Vector3d expected = Eigen::Vector3d(-1, 0, 3) / std::sqrt(10.0);
  EXPECT_NEAR((p->normal - expected).norm(), 0.0, 1e-15);
  EXPECT_NEAR(p->max_distance, 5.76, 1e-12);
  EXPECT_NEAR(p->min_distance, 5.76 / std::pow(1.2, 7), 1e-12);
  EXPECT_EQ(p->descriptor[0], k1->data->features.descriptor(2)[0]);  // two views: the first (keypoint 2 of k1)

  // A bad point is left alone.
  p->bad = true;
  p->max_distance = -1;
  refresher.Refresh(p);
  EXPECT_EQ(p->max_distance, -1);
}

TEST(MedianDepth, IsTheUpperMedianOfTheGoodPointsDepths) {
  MapBuilder m(10);
  KeyFrame* k1 = m.AddKeyFrame(1, {0, 0, 1});  // centre z = 1: depth = z_w - 1
  KeyFrame* k2 = m.AddKeyFrame(2, {1, 0, 0});
  EXPECT_EQ(MedianDepth(*k1), -1.0);  // no points
  for (double z : {5.0, 2.0, 4.0, 3.0}) m.AddPoint({k1, k2}, {0.5, 0.2, z});
  // depths 4, 1, 3, 2 -> sorted 1, 2, 3, 4 -> element 4 / 2 = 2: depth 3.
  EXPECT_DOUBLE_EQ(MedianDepth(*k1), 3.0);
  MapPoint* far = m.AddPoint({k1, k2}, {0, 0, 101});
  EXPECT_DOUBLE_EQ(MedianDepth(*k1), 3.0);  // 1, 2, 3, 4, 100 -> element 2
  far->bad = true;
  m.AddPoint({k1, k2}, {0, 0, 1.5});  // 0.5, 1, 2, 3, 4 -> element 2: depth 2 (the bad point does not count)
  EXPECT_DOUBLE_EQ(MedianDepth(*k1), 2.0);
}

}  // namespace
}  // namespace attslam::mapping
