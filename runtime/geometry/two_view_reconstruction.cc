// Two-view initialisation, second half: the motion hypotheses of the chosen model and their check by
// triangulation (ORB-SLAM's ReconstructH / ReconstructF / CheckRT), see two_view.h and two_view_internal.h.
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "runtime/geometry/triangulation.h"
#include "runtime/geometry/two_view_internal.h"

namespace attslam::geometry::two_view_internal {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

int CountInliers(const std::vector<char>& inliers) {
  return static_cast<int>(std::count(inliers.begin(), inliers.end(), 1));
}

namespace {

RtCheck CheckRt(const Matrix3d& R, const Vector3d& t, const Matrix3d& K, const Correspondences& c,
                const std::vector<char>& inliers, double th2) {
  RtCheck check;
  check.points.assign(c.x1.size(), Vector3d::Zero());
  check.triangulated.assign(c.x1.size(), 0);
  Matrix34d P1 = Matrix34d::Zero();  // K [I | 0]
  P1.leftCols<3>() = K;
  Matrix34d P2;  // K [R | t]
  P2 << K * R, K * t;
  const Vector3d O2 = -R.transpose() * t;  // centre of camera 2 in frame 1
  std::vector<double> cos_parallax;
  cos_parallax.reserve(c.x1.size());
  for (int i = 0; i < c.size(); ++i) {
    if (!inliers[i]) continue;
    Vector3d X1;
    if (!TriangulateDlt(P1, P2, c.x1[i], c.x2[i], &X1)) continue;
    const double cos_par = ParallaxCosine(X1, Vector3d::Zero(), O2);
    const bool has_parallax = cos_par < kCosParallaxAtInfinity;
    const Vector3d X2 = R * X1 + t;
    if (has_parallax && (X1.z() <= 0.0 || X2.z() <= 0.0)) continue;
    if ((c.x1[i] - (K * X1).hnormalized()).squaredNorm() > th2) continue;
    if ((c.x2[i] - (K * X2).hnormalized()).squaredNorm() > th2) continue;
    cos_parallax.push_back(cos_par);
    check.points[i] = X1;
    check.triangulated[i] = has_parallax;
    ++check.num_good;
  }
  if (!cos_parallax.empty()) {
    // Ascending cosines are descending angles: the element at kParallaxRank is the 51st largest parallax.
    const std::size_t k = std::min(kParallaxRank, cos_parallax.size() - 1);
    std::nth_element(cos_parallax.begin(), cos_parallax.begin() + static_cast<std::ptrdiff_t>(k), cos_parallax.end());
    check.parallax_deg = std::acos(std::clamp(cos_parallax[k], -1.0, 1.0)) * 180.0 / std::numbers::pi;
  }
  return check;
}

// Faugeras & Lustman (1988). For the plane n^T X1 = d seen by both cameras, X2 = R X1 + t = (R + t n^T / d) X1,
// so A = K^-1 H21 K ~ d R + t n^T (up to scale, t and d absorbed). With A = U diag(d1, d2, d3) V^T, s = det U det V:
//   diag(d1, d2, d3) = d' R' + t' n'^T,  R = s U R' V^T,  t = U t',  n = V n'.
// For d1 > d2 > d3, n' = (x1, 0, x3) with x1 = e1 sqrt((d1^2 - d2^2) / (d1^2 - d3^2)),
// x3 = e3 sqrt((d2^2 - d3^2) / (d1^2 - d3^2)), e1, e3 = +-1, and two cases of d' = +-d2:
//   d' = d2:  R' = [c 0 -s; 0 1 0; s 0 c], c = (d2^2 + d1 d3) / ((d1 + d3) d2),
//             s = e1 e3 sqrt((d1^2 - d2^2)(d2^2 - d3^2)) / ((d1 + d3) d2),  t' = (d1 - d3) (x1, 0, -x3);
//   d' = -d2: R' = [c 0 s; 0 -1 0; s 0 -c], c = (d1 d3 - d2^2) / ((d1 - d3) d2),
//             s = e1 e3 sqrt((d1^2 - d2^2)(d2^2 - d3^2)) / ((d1 - d3) d2),  t' = (d1 + d3) (x1, 0, x3).
// t is returned with unit norm. False when two singular values coincide (pure rotation: A ~ R, n undefined).
bool DecomposeHomography(const Matrix3d& A, std::array<Motion, 8>* solutions, std::string* why) {
  const Eigen::JacobiSVD<Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Matrix3d& U = svd.matrixU();
  const Matrix3d& V = svd.matrixV();
  const double s = U.determinant() * V.determinant();
  const double d1 = svd.singularValues()(0), d2 = svd.singularValues()(1), d3 = svd.singularValues()(2);
  if (!(d1 / d2 >= 1.00001 && d2 / d3 >= 1.00001)) {  // also d2 = d3 = 0 (NaN)
    *why = "singular values of K^-1 H K nearly equal (d1/d2 = " + Num(d1 / d2) + ", d2/d3 = " + Num(d2 / d3) +
           "): pure rotation, no parallax";
    return false;
  }
  const double a1 = std::sqrt((d1 * d1 - d2 * d2) / (d1 * d1 - d3 * d3));
  const double a3 = std::sqrt((d2 * d2 - d3 * d3) / (d1 * d1 - d3 * d3));
  const double root = std::sqrt((d1 * d1 - d2 * d2) * (d2 * d2 - d3 * d3));
  const double c_pos = (d2 * d2 + d1 * d3) / ((d1 + d3) * d2), s_pos = root / ((d1 + d3) * d2);
  const double c_neg = (d1 * d3 - d2 * d2) / ((d1 - d3) * d2), s_neg = root / ((d1 - d3) * d2);
  int k = 0;
  for (const double e1 : {1.0, -1.0}) {
    for (const double e3 : {1.0, -1.0}) {
      const double x1 = e1 * a1, x3 = e3 * a3, sign = e1 * e3;
      Matrix3d Rp;
      Rp << c_pos, 0.0, -sign * s_pos, 0.0, 1.0, 0.0, sign * s_pos, 0.0, c_pos;
      (*solutions)[k++] = {s * U * Rp * V.transpose(), (U * Vector3d(x1, 0.0, -x3)).normalized()};
      Rp << c_neg, 0.0, sign * s_neg, 0.0, -1.0, 0.0, sign * s_neg, 0.0, -c_neg;
      (*solutions)[k++] = {s * U * Rp * V.transpose(), (U * Vector3d(x1, 0.0, x3)).normalized()};
    }
  }
  return true;
}

std::string Counts(const RtCheck& best, int inliers) {
  return std::to_string(best.num_good) + " good points of " + std::to_string(inliers) + " inliers, parallax " +
         Num(best.parallax_deg) + " deg";
}

// E21 = U diag(1, 1, 0) V^T has t21 ~ +-u3 and R21 = U W V^T or U W^T V^T (sign fixed to det = +1), with
// W = [0 -1 0; 1 0 0; 0 0 1]: four hypotheses, only one of which has the points in front of both cameras.
std::array<Motion, 4> DecomposeEssential(const Matrix3d& E21) {
  const Eigen::JacobiSVD<Matrix3d> svd(E21, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Matrix3d& U = svd.matrixU();
  const Matrix3d& V = svd.matrixV();
  Matrix3d W;
  W << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  Matrix3d Ra = U * W * V.transpose();
  if (Ra.determinant() < 0.0) Ra = -Ra;
  Matrix3d Rb = U * W.transpose() * V.transpose();
  if (Rb.determinant() < 0.0) Rb = -Rb;
  const Vector3d t = U.col(2).normalized();
  return {{{Ra, t}, {Rb, t}, {Ra, -t}, {Rb, -t}}};
}

}  // namespace

// ORB-SLAM's ReconstructH acceptance: the best of the 8 hypotheses must beat the second clearly (second < 0.75
// best), have parallax >= min, and more good points than min_triangulated and than 90% of the inliers.
Reconstruction ReconstructHomography(const ModelFit& fit, const Matrix3d& K, const Correspondences& c,
                                     const TwoViewOptions& options) {
  Reconstruction rec;
  std::array<Motion, 8> solutions;
  if (!DecomposeHomography(K.inverse() * fit.M21 * K, &solutions, &rec.message)) {
    rec.failure = TwoViewFailure::kPureRotation;
    return rec;
  }
  const int n_inliers = CountInliers(fit.inliers);
  const double th2 = 4.0 * options.sigma * options.sigma;
  int second_good = 0;
  int best_index = -1;
  for (int i = 0; i < 8; ++i) {
    RtCheck check = CheckRt(solutions[i].R21, solutions[i].t21, K, c, fit.inliers, th2);
    if (check.num_good > rec.check.num_good) {
      second_good = rec.check.num_good;
      rec.check = std::move(check);
      best_index = i;
    } else if (check.num_good > second_good) {
      second_good = check.num_good;
    }
  }
  if (best_index < 0) {
    rec.failure = TwoViewFailure::kNoTriangulation;
    rec.message = "none of the 8 solutions triangulates a point (" + std::to_string(n_inliers) + " inliers)";
    return rec;
  }
  const RtCheck& best = rec.check;
  if (!(second_good < 0.75 * best.num_good)) {
    rec.failure = TwoViewFailure::kAmbiguous;
    rec.message = "no clear winner among the 8 solutions (best " + Counts(best, n_inliers) + "; second " +
                  std::to_string(second_good) + " good points): low parallax or ambiguous geometry";
  } else if (!(best.parallax_deg >= options.min_parallax_deg)) {
    rec.failure = TwoViewFailure::kLowParallax;
    rec.message =
        "parallax too low: " + Counts(best, n_inliers) + ", need >= " + Num(options.min_parallax_deg) + " deg";
  } else if (!(best.num_good > options.min_triangulated && best.num_good > 0.9 * n_inliers)) {
    rec.failure = TwoViewFailure::kTooFewTriangulated;
    rec.message = "too few triangulated: " + Counts(best, n_inliers) + ", need > " +
                  std::to_string(options.min_triangulated) + " and > 90% of the inliers";
  } else {
    rec.ok = true;
    rec.motion = solutions[best_index];
  }
  return rec;
}

// ORB-SLAM's ReconstructF acceptance: the best of the 4 hypotheses needs max(90% of the inliers,
// min_triangulated) good points, no other hypothesis may come within 70% of it, and its parallax must exceed min.
Reconstruction ReconstructFundamental(const ModelFit& fit, const Matrix3d& K, const Correspondences& c,
                                      const TwoViewOptions& options) {
  Reconstruction rec;
  const auto solutions = DecomposeEssential(K.transpose() * fit.M21 * K);
  const int n_inliers = CountInliers(fit.inliers);
  const double th2 = 4.0 * options.sigma * options.sigma;
  std::array<RtCheck, 4> checks;
  int best_index = 0;
  for (int i = 0; i < 4; ++i) {
    checks[i] = CheckRt(solutions[i].R21, solutions[i].t21, K, c, fit.inliers, th2);
    if (checks[i].num_good > checks[best_index].num_good) best_index = i;
  }
  const RtCheck& best = checks[best_index];
  const int min_good = std::max(static_cast<int>(0.9 * n_inliers), options.min_triangulated);
  const auto similar =
      std::count_if(checks.begin(), checks.end(), [&](const RtCheck& ch) { return ch.num_good > 0.7 * best.num_good; });
  if (best.num_good < min_good) {
    rec.failure = TwoViewFailure::kTooFewTriangulated;
    rec.message = "too few triangulated: " + Counts(best, n_inliers) + ", need >= " + std::to_string(min_good);
  } else if (similar > 1) {
    rec.failure = TwoViewFailure::kAmbiguous;
    rec.message = "no clear winner among the 4 solutions (best " + Counts(best, n_inliers) + "; " +
                  std::to_string(similar) + " within 70% of it): low parallax or ambiguous geometry";
  } else if (!(best.parallax_deg > options.min_parallax_deg)) {
    rec.failure = TwoViewFailure::kLowParallax;
    rec.message = "parallax too low: " + Counts(best, n_inliers) + ", need > " + Num(options.min_parallax_deg) + " deg";
  } else {
    rec.ok = true;
    rec.motion = solutions[best_index];
  }
  rec.check = best;
  return rec;
}

}  // namespace attslam::geometry::two_view_internal
