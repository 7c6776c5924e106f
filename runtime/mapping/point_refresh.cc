#include "runtime/mapping/point_refresh.h"

#include <algorithm>

namespace attslam::mapping {

PointRefresher::PointRefresher(kernels::Isa isa, const frontend::ScalePyramid& pyramid)
    : matcher_(kernels::orb::SelectHammingKernels(isa)), pyramid_(pyramid) {}

void PointRefresher::Refresh(map::MapPoint* point) {
  UpdateDescriptor(point);
  UpdateGeometry(point);
}

void PointRefresher::UpdateDescriptor(map::MapPoint* point) {
  if (point->bad || point->observations.empty()) return;
  rows_.clear();
  for (const auto& [kf, i] : point->observations) rows_.push_back(kf->data->features.descriptor(i));
  const int best = matching::MostDistinctiveDescriptor(matcher_, rows_, &scratch_);
  std::copy_n(rows_[best], 32, point->descriptor.begin());
}

double MedianDepth(const map::KeyFrame& kf) {
  std::vector<double> depths;
  depths.reserve(kf.points.size());
  const Eigen::Matrix3d R = kf.T_c_w.rotation();
  const Eigen::Vector3d t = kf.T_c_w.translation();
  for (const map::MapPoint* p : kf.points) {
    if (p != nullptr && !p->bad) depths.push_back((R * p->p_w + t).z());
  }
  if (depths.empty()) return -1.0;
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  return depths[depths.size() / 2];
}

}  // namespace attslam::mapping
