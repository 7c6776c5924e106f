// What a map point derives from its observations, recomputed whenever they change (a keyframe inserted, a point
// triangulated or fused), and the median scene depth of a keyframe. Shared by the mapping parts.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/common/isa.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/map_types.h"
#include "runtime/matching/matcher.h"

namespace attslam::mapping {

// Refresh(p) = ORB-SLAM's ComputeDistinctiveDescriptors + UpdateNormalAndDepth:
//   descriptor: the observation's descriptor with the least median Hamming distance to the others
//               (matching::MostDistinctiveDescriptor; ties: the first observation);
//   geometry:   map::Map::UpdatePointGeometry (mean viewing direction, scale-invariance range).
// The two read disjoint fields and write disjoint fields, so their order does not matter. Bad points and points
// without observations are left as they are. Owns its scratch (and a matcher for the Hamming kernel): one per
// mapping thread.
class PointRefresher {
 public:
  PointRefresher(kernels::Isa isa, const frontend::ScalePyramid& pyramid);

  void Refresh(map::MapPoint* point);
  void UpdateDescriptor(map::MapPoint* point);
  void UpdateGeometry(map::MapPoint* point) const { map::Map::UpdatePointGeometry(point, pyramid_); }
  const frontend::ScalePyramid& pyramid() const { return pyramid_; }

 private:
  matching::Matcher matcher_;
  frontend::ScalePyramid pyramid_;
  std::vector<const std::uint8_t*> rows_;
  std::vector<int> scratch_;
};

// The median depth z of kf's good points in kf's camera frame (the upper median, element n / 2 of the sorted
// depths), or -1 when it has none (ORB-SLAM's ComputeSceneMedianDepth).
double MedianDepth(const map::KeyFrame& kf);

}  // namespace attslam::mapping
