#include "runtime/mapping/triangulation.h"

#include "runtime/geometry/triangulation.h"

namespace attslam::mapping {

TriangulationView TriangulationView::Of(const map::KeyFrame& kf) {
  TriangulationView v;
  v.features = &kf.data->features;
  v.T_c_w = kf.T_c_w;
  v.R_c_w = kf.T_c_w.rotation();
  v.centre = kf.center();
  v.P = kf.T_c_w.matrix3x4();
  return v;
}

PointTriangulator::PointTriangulator(const Camera& camera, const frontend::ScalePyramid& pyramid, kernels::Isa isa,
                                     int neighbours, double ratio, double min_baseline_depth_ratio)
    : camera_(camera),
      K_(camera.K()),
      K_inv_(camera.K().inverse()),
      pyramid_(pyramid),
      matcher_(kernels::orb::SelectHammingKernels(isa)),
      neighbours_(neighbours),
      ratio_(ratio),
      min_baseline_depth_ratio_(min_baseline_depth_ratio) {}

TriangulatedPoint PointTriangulator::Check(const TriangulationView& v1, int i1, const TriangulationView& v2,
                                           int i2) const {
  TriangulatedPoint out;
  const frontend::FrameFeatures& f1 = *v1.features;
  const frontend::FrameFeatures& f2 = *v2.features;
  const Eigen::Vector2d& u1 = f1.undistorted[i1];
  const Eigen::Vector2d& u2 = f2.undistorted[i2];
  const Eigen::Vector3d xn1 = K_inv_ * u1.homogeneous();
  const Eigen::Vector3d xn2 = K_inv_ * u2.homogeneous();
  const Eigen::Vector3d ray1 = v1.R_c_w.transpose() * xn1;
  const Eigen::Vector3d ray2 = v2.R_c_w.transpose() * xn2;
  const double cos_parallax = ray1.dot(ray2) / (ray1.norm() * ray2.norm());
  if (!(cos_parallax > kMinCosParallax && cos_parallax < kMaxCosParallax)) {
    out.verdict = TriangulationVerdict::kLowParallax;
    return out;
  }
  Eigen::Vector3d X;
  if (!geometry::TriangulateDlt(v1.P, v2.P, xn1.head<2>(), xn2.head<2>(), &X)) {
    out.verdict = TriangulationVerdict::kNoSolution;
    return out;
  }
  const Eigen::Vector3d p1 = v1.T_c_w * X, p2 = v2.T_c_w * X;
  if (p1.z() <= 0 || p2.z() <= 0) {
    out.verdict = TriangulationVerdict::kBehindCamera;
    return out;
  }
  const int l1 = f1.level(i1), l2 = f2.level(i2);
  auto reprojection_ok = [&](const Eigen::Vector3d& p, const Eigen::Vector2d& u, int level) {
    const Eigen::Vector2d proj(camera_.fx() * p.x() / p.z() + camera_.cx(),
                               camera_.fy() * p.y() / p.z() + camera_.cy());
    return (proj - u).squaredNorm() <= kChi2Mono * pyramid_.sigma2[level];
  };
  if (!reprojection_ok(p1, u1, l1) || !reprojection_ok(p2, u2, l2)) {
    out.verdict = TriangulationVerdict::kReprojection;
    return out;
  }
  // Scale consistency: the distance ratio must agree with the octave ratio within 1.5 x the scale factor.
  const double dist1 = (X - v1.centre).norm(), dist2 = (X - v2.centre).norm();
  if (dist1 == 0 || dist2 == 0) {  // unreachable after the depth check; kept so the ratio below is defined
    out.verdict = TriangulationVerdict::kScale;
    return out;
  }
  const double ratio_dist = dist2 / dist1;
  const double ratio_octave = pyramid_.scale[l1] / pyramid_.scale[l2];
  const double ratio_factor = 1.5 * pyramid_.scale_factor;
  if (ratio_dist * ratio_factor < ratio_octave || ratio_dist > ratio_octave * ratio_factor) {
    out.verdict = TriangulationVerdict::kScale;
    return out;
  }
  out.p_w = X;
  return out;
}

int PointTriangulator::Run(map::KeyFrame* kf1, PointRefresher* refresher, map::Map* map, RecentPoints* recent) {
  const std::vector<map::KeyFrame*> neighbours = kf1->BestCovisible(neighbours_);
  const TriangulationView v1 = TriangulationView::Of(*kf1);
  const frontend::FrameFeatures& f1 = *v1.features;
  use1_.resize(f1.size());
  for (std::size_t i = 0; i < f1.size(); ++i) use1_[i] = kf1->points[i] == nullptr;
  int created = 0;
  for (map::KeyFrame* kf2 : neighbours) {
    const TriangulationView v2 = TriangulationView::Of(*kf2);
    const double baseline = (v2.centre - v1.centre).norm();
    const double median_depth = MedianDepth(*kf2);
    if (median_depth <= 0 || baseline / median_depth < min_baseline_depth_ratio_) continue;  // too little parallax
    const frontend::FrameFeatures& f2 = *v2.features;
    const Eigen::Matrix3d F21 = geometry::FundamentalFromPoses(v1.T_c_w, v2.T_c_w, K_, K_);
    // The epipole in image 2: where camera 1's centre projects.
    const Eigen::Vector3d c1_in_2 = v2.T_c_w * v1.centre;
    Eigen::Vector2d epipole;
    const bool has_epipole = c1_in_2.z() > 0;
    if (has_epipole) epipole = (K_ * (c1_in_2 / c1_in_2.z())).head<2>();
    use2_.resize(f2.size());
    for (std::size_t i = 0; i < f2.size(); ++i) use2_[i] = kf2->points[i] == nullptr;
    pairs_.clear();
    matcher_.SearchForTriangulation(f1, f2, F21, has_epipole ? &epipole : nullptr, pyramid_, use1_, use2_, &pairs_,
                                    ratio_);

    for (const auto& [i1, i2] : pairs_) {
      if (!use1_[i1]) continue;  // got a point from an earlier neighbour
      const TriangulatedPoint t = Check(v1, i1, v2, i2);
      if (t.verdict != TriangulationVerdict::kOk) continue;
      map::MapPoint* p = map->AddPoint(t.p_w, kf1);
      map::Map::AddObservation(p, kf1, i1);
      map::Map::AddObservation(p, kf2, i2);
      refresher->Refresh(p);
      use1_[i1] = 0;
      use2_[i2] = 0;
      recent->Add(p);
      ++created;
    }
  }
  return created;
}

}  // namespace attslam::mapping
