#include "runtime/eval/alignment.h"

#include <string>

#include <Eigen/SVD>

#include "kernels/common/format.h"

namespace attslam::eval {

std::string_view AlignmentName(Alignment alignment) {
  switch (alignment) {
    case Alignment::kNone:
      return "none";
    case Alignment::kSe3:
      return "se3";
    case Alignment::kSim3:
      return "sim3";
  }
  return "?";
}

Result<Alignment> ParseAlignment(std::string_view name) {
  if (name == "none") return Alignment::kNone;
  if (name == "se3") return Alignment::kSe3;
  if (name == "sim3") return Alignment::kSim3;
  return Status::InvalidArgument("align: expected none, se3 or sim3, got '" + std::string(name) + "'");
}

Result<Sim3d> UmeyamaAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale) {
  if (src.cols() != dst.cols()) {
    return Status::InvalidArgument("Umeyama alignment: " + std::to_string(src.cols()) + " source points but " +
                                   std::to_string(dst.cols()) + " destination points");
  }
  const Eigen::Index n = src.cols();
  if (n < 3) {
    return Status::InvalidArgument("Umeyama alignment needs at least 3 point pairs, got " + std::to_string(n));
  }
  const Eigen::Vector3d mu_x = src.rowwise().mean();
  const Eigen::Vector3d mu_y = dst.rowwise().mean();
  const Eigen::Matrix3Xd xc = src.colwise() - mu_x;
  const Eigen::Matrix3Xd yc = dst.colwise() - mu_y;
  const double inv_n = 1.0 / static_cast<double>(n);
  const double sigma_x2 = xc.squaredNorm() * inv_n;
  const Eigen::Matrix3d sigma = yc * xc.transpose() * inv_n;

  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  // rank(Sigma) >= 2 is needed for a unique rotation; relative to d1 so the test does not depend on units.
  if (!(sigma_x2 > 0) || !(d(0) > 0) || d(1) <= 1e-12 * d(0)) {
    return Status::Numerical("Umeyama alignment is degenerate: the " + std::to_string(n) +
                             " points are coincident or collinear (singular values of the covariance " +
                             MessageNumber(d(0)) + ", " + MessageNumber(d(1)) + ", " + MessageNumber(d(2)) + ")");
  }
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  Eigen::Vector3d s_diag(1, 1, 1);
  if (U.determinant() * V.determinant() < 0) s_diag(2) = -1;
  const Eigen::Matrix3d R = U * s_diag.asDiagonal() * V.transpose();
  const double scale = with_scale ? d.dot(s_diag) / sigma_x2 : 1.0;
  const Eigen::Vector3d t = mu_y - scale * R * mu_x;
  return Sim3d(scale, Eigen::Quaterniond(R), t);
}

Result<AlignmentResult> AlignTrajectories(const Trajectory& gt, const Trajectory& est, const Association& assoc,
                                          Alignment alignment) {
  AlignmentResult r;
  r.alignment = alignment;
  if (alignment == Alignment::kNone) return r;
  const auto n = static_cast<Eigen::Index>(assoc.size());
  if (n < 3) {
    return Status::InvalidArgument(std::string(AlignmentName(alignment)) +
                                   " alignment needs at least 3 associated pose pairs, found " + std::to_string(n) +
                                   " between " + DescribeTrajectory("ground truth", gt) + " and " +
                                   DescribeTrajectory("estimate", est));
  }
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const PosePair& p = assoc.pairs[static_cast<std::size_t>(k)];
    src.col(k) = est.poses[p.est].T_w_x.translation();
    dst.col(k) = gt.poses[p.gt].T_w_x.translation();
  }
  Result<Sim3d> S = UmeyamaAlignment(src, dst, alignment == Alignment::kSim3);
  if (!S.ok()) return S.status().WithContext("aligning " + DescribeTrajectory("estimate", est));
  r.S_gt_est = *S;
  r.scale = S->scale();
  return r;
}

}  // namespace attslam::eval
