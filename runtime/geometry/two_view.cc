#include "runtime/geometry/two_view.h"

#include <tbb/parallel_invoke.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <type_traits>
#include <utility>

#include "runtime/geometry/triangulation.h"
#include "runtime/geometry/two_view_internal.h"

namespace attslam::geometry {

namespace two_view_internal {

std::string Num(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, 4);
  return std::string(buf, res.ptr);
}

}  // namespace two_view_internal

namespace {

using namespace two_view_internal;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;




// ORB-SLAM's normalisation: centre on the centroid, scale each axis by 1 / mean |deviation|, so the DLT columns
// have comparable magnitude (Hartley). Returns T with xn~ = T x~.
Matrix3d Normalise(const std::vector<Vector2d>& x, std::vector<Vector2d>* xn) {
  const double n = static_cast<double>(x.size());
  const Vector2d mean = std::accumulate(x.begin(), x.end(), Vector2d(Vector2d::Zero())) / n;
  Vector2d dev = Vector2d::Zero();
  for (const Vector2d& p : x) dev += (p - mean).cwiseAbs();
  dev /= n;
  const double sx = dev.x() > 0.0 ? 1.0 / dev.x() : 1.0;  // all points on a line: degenerate, scored as such
  const double sy = dev.y() > 0.0 ? 1.0 / dev.y() : 1.0;
  xn->resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    (*xn)[i] = Vector2d(sx * (x[i].x() - mean.x()), sy * (x[i].y() - mean.y()));
  }
  Matrix3d T;
  T << sx, 0.0, -sx * mean.x(), 0.0, sy, -sy * mean.y(), 0.0, 0.0, 1.0;
  return T;
}

// Minimal sets of 8 distinct matches, one per RANSAC iteration: a partial Fisher-Yates shuffle per set.
std::vector<Sample> DrawSamples(int num_matches, int iterations, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> pool(static_cast<std::size_t>(num_matches));
  std::vector<Sample> samples(static_cast<std::size_t>(iterations));
  for (Sample& s : samples) {
    std::iota(pool.begin(), pool.end(), 0);
    for (int j = 0; j < kSampleSize; ++j) {
      std::uniform_int_distribution<int> pick(j, num_matches - 1);
      std::swap(pool[static_cast<std::size_t>(j)], pool[static_cast<std::size_t>(pick(rng))]);
      s[static_cast<std::size_t>(j)] = pool[static_cast<std::size_t>(j)];
    }
  }
  return samples;
}

// The linear systems A m = 0 of the models, m = the model's entries row-major, for normalised matches:
//   homography (DLT), x2~ ~ H x1~: two rows per pair,
//     [ 0  -x1~^T  v2 x1~^T ] h = 0,   [ x1~^T  0  -u2 x1~^T ] h = 0;
//   fundamental (8-point), x2~^T F x1~ = 0: one row per pair, (x2~ kron x1~)^T f = 0.
// m is the right singular vector of A's smallest singular value. A minimal sample's system lives on the stack;
// the re-fit on all inliers has one row (or two) per inlier.
constexpr int kRefitRounds = 3;
using SampleSystem = Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::ColMajor, 2 * kSampleSize, 9>;
using InlierSystem = Eigen::Matrix<double, Eigen::Dynamic, 9>;

template <typename System>
Matrix3d NullSpaceModel(const System& A) {
  Eigen::Matrix<double, 9, 1> m;
  if constexpr (std::is_same_v<System, SampleSystem>) {
    // Minimal samples, 2 x 200 per initialisation attempt, where 9x9 Jacobi SVDs were a fifth of the samples of a
    // run's first 32 frames (perf, built-in flight); the cheaper solutions below give the SVD's vector up to sign
    // and rounding (a model's scale and sign do not matter).
    if (A.rows() == 9) {
      // 8-point F: 8 equations (and a zero padding row) with an exact null vector, the last column of Q in
      // A^T = Q R (Householder), orthogonal to every row of A.
      const Eigen::HouseholderQR<Eigen::Matrix<double, 9, kSampleSize>> qr(A.topRows(kSampleSize).transpose());
      m = qr.householderQ() * Eigen::Matrix<double, 9, 1>::Unit(8);
    } else {
      // H from 8 pairs, 16 equations: the least-squares null vector is the eigenvector of A^T A's smallest
      // eigenvalue. Normalised coordinates keep A's entries near 1, so squaring its condition costs no accuracy
      // a 0.5 px fit can see.
      const Eigen::Matrix<double, 9, 9> AtA = A.transpose() * A;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA);
      m = eig.eigenvectors().col(0);  // eigenvalues ascending
    }
  } else {
    const Eigen::JacobiSVD<System> svd(A, Eigen::ComputeFullV);
    m = svd.matrixV().col(8);
  }
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data());
}

template <typename System>
Matrix3d SolveHomography(std::span<const Vector2d> p1, std::span<const Vector2d> p2) {
  System A(2 * static_cast<Eigen::Index>(p1.size()), 9);
  for (std::size_t i = 0; i < p1.size(); ++i) {
    const double u1 = p1[i].x(), v1 = p1[i].y(), u2 = p2[i].x(), v2 = p2[i].y();
    const auto r = 2 * static_cast<Eigen::Index>(i);
    A.row(r) << 0.0, 0.0, 0.0, -u1, -v1, -1.0, v2 * u1, v2 * v1, v2;
    A.row(r + 1) << u1, v1, 1.0, 0.0, 0.0, 0.0, -u2 * u1, -u2 * v1, -u2;
  }
  return NullSpaceModel(A);
}

// The system is padded with zero rows to 9 (a minimal sample has 8), so that the SVD is of a tall matrix. The
// solution is then projected to the nearest rank-2 matrix (smallest singular value zeroed): every epipolar line
// passes through the epipole.
template <typename System>
Matrix3d SolveFundamental(std::span<const Vector2d> p1, std::span<const Vector2d> p2) {
  System A = System::Zero(std::max<Eigen::Index>(static_cast<Eigen::Index>(p1.size()), 9), 9);
  for (std::size_t i = 0; i < p1.size(); ++i) {
    const double u1 = p1[i].x(), v1 = p1[i].y(), u2 = p2[i].x(), v2 = p2[i].y();
    A.row(static_cast<Eigen::Index>(i)) << u2 * u1, u2 * v1, u2, v2 * u1, v2 * v1, v2, u1, v1, 1.0;
  }
  const Eigen::JacobiSVD<Matrix3d> svd(NullSpaceModel(A), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vector3d s = svd.singularValues();
  s(2) = 0.0;
  return svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
}

// S += th - chi^2 for each side whose chi^2 <= th (a NaN chi^2, from a degenerate model, is an outlier).
inline bool Accumulate(double chi2, double inlier_threshold, double score_offset, double* score) {
  if (!(chi2 <= inlier_threshold)) return false;
  *score += score_offset - chi2;
  return true;
}

// Symmetric transfer: chi^2 = |x1 - pi(H12 x2~)|^2 / sigma^2 and |x2 - pi(H21 x1~)|^2 / sigma^2, 2 dof each.
double ScoreHomography(const Matrix3d& H21, const Correspondences& c, double inv_sigma2, std::vector<char>* inliers) {
  const Matrix3d H12 = H21.inverse();
  double score = 0.0;
  for (int i = 0; i < c.size(); ++i) {
    const double e1 = (c.x1[i] - (H12 * c.x2[i].homogeneous()).hnormalized()).squaredNorm() * inv_sigma2;
    const double e2 = (c.x2[i] - (H21 * c.x1[i].homogeneous()).hnormalized()).squaredNorm() * inv_sigma2;
    const bool in1 = Accumulate(e1, kChi2Dof2, kChi2Dof2, &score);
    const bool in2 = Accumulate(e2, kChi2Dof2, kChi2Dof2, &score);
    (*inliers)[i] = in1 && in2;
  }
  return score;
}

// Symmetric epipolar distance: chi^2 = d(x2, F21 x1~)^2 / sigma^2 and d(x1, F21^T x2~)^2 / sigma^2, 1 dof each;
// inliers below 3.841, scored against 5.991 like H so that S_H and S_F are comparable.
double ScoreFundamental(const Matrix3d& F21, const Correspondences& c, double inv_sigma2, std::vector<char>* inliers) {
  const Matrix3d F12 = F21.transpose();
  double score = 0.0;
  for (int i = 0; i < c.size(); ++i) {
    const double e2 = EpipolarLineDistanceSquared(F21, c.x1[i], c.x2[i]) * inv_sigma2;
    const double e1 = EpipolarLineDistanceSquared(F12, c.x2[i], c.x1[i]) * inv_sigma2;
    const bool in2 = Accumulate(e2, kChi2Dof1, kChi2Dof2, &score);
    const bool in1 = Accumulate(e1, kChi2Dof1, kChi2Dof2, &score);
    (*inliers)[i] = in1 && in2;
  }
  return score;
}


// Keeps the best-scoring model over the samples. solve(p1n, p2n) fits normalised points; denormalise maps the
// model back to pixels (H21 = T2^-1 Hn T1, F21 = T2^T Fn T1), where score(M21, &inliers) judges it.
template <typename Solve, typename Denormalise, typename Score>
ModelFit BestModel(const std::vector<Sample>& samples, const Correspondences& cn, Solve solve, Denormalise denormalise,
                   Score score) {
  ModelFit best;
  best.inliers.assign(cn.x1.size(), 0);
  std::vector<char> current(cn.x1.size(), 0);
  std::array<Vector2d, kSampleSize> p1, p2;
  for (const Sample& s : samples) {
    for (int j = 0; j < kSampleSize; ++j) {
      p1[j] = cn.x1[s[j]];
      p2[j] = cn.x2[s[j]];
    }
    const Matrix3d M21 = denormalise(solve(p1, p2));
    const double sc = score(M21, current);
    if (sc > best.score) {
      best.M21 = M21;
      best.score = sc;
      best.inliers.swap(current);
    }
  }
  return best;
}

// Local optimisation of the RANSAC winner (not in ORB-SLAM2; the re-estimation step of Hartley & Zisserman's
// algorithm 4.6 / 11.4): re-solve on all inliers, re-score, and keep the re-fit while it scores higher. A minimal
// sample's model fits the noise of its 8 points exactly; the fit over all inliers averages it out. (Reweighting
// the rows towards the Sampson / transfer error was tried: no measurable gain at 0.5 px.)
template <typename Solve, typename Denormalise, typename Score>
void RefitOnInliers(const Correspondences& cn, Solve solve, Denormalise denormalise, Score score, ModelFit* fit) {
  std::vector<Vector2d> p1, p2;
  std::vector<char> current(cn.x1.size(), 0);
  for (int round = 0; round < kRefitRounds; ++round) {
    p1.clear();
    p2.clear();
    for (std::size_t i = 0; i < cn.x1.size(); ++i) {
      if (!fit->inliers[i]) continue;
      p1.push_back(cn.x1[i]);
      p2.push_back(cn.x2[i]);
    }
    if (p1.size() <= static_cast<std::size_t>(kSampleSize)) return;
    const Matrix3d M21 = denormalise(solve(p1, p2));
    const double sc = score(M21, current);
    if (!(sc > fit->score)) return;
    fit->M21 = M21;
    fit->score = sc;
    fit->inliers.swap(current);
  }
}


Status Bad(std::string_view field, std::string_view expected, double got) {
  return Status::InvalidArgument("TwoViewOptions." + std::string(field) + ": must be " + std::string(expected) +
                                 ", got " + Num(got));
}

Status ValidateInput(const Eigen::Matrix3d& K, std::span<const Vector2d> kp1, std::span<const Vector2d> kp2,
                     std::span<const TwoViewMatch> matches) {
  if (!K.allFinite() || !K.fullPivLu().isInvertible()) {
    return Status::InvalidArgument("two-view initialisation: K must be a finite invertible 3x3 matrix, got det " +
                                   Num(K.determinant()));
  }
  for (std::size_t m = 0; m < matches.size(); ++m) {
    const auto check = [&](int index, std::span<const Vector2d> kp, const std::string& name) -> Status {
      const std::string what = "two-view initialisation: match " + std::to_string(m) + ": ";
      if (index < 0 || static_cast<std::size_t>(index) >= kp.size()) {
        return Status::InvalidArgument(what + name + " = " + std::to_string(index) + " out of range [0, " +
                                       std::to_string(kp.size()) + ")");
      }
      if (kp[static_cast<std::size_t>(index)].allFinite()) return Status::Ok();
      return Status::InvalidArgument(what + "keypoint " + name + " = " + std::to_string(index) + " is not finite");
    };
    ATTSLAM_RETURN_IF_ERROR(check(matches[m].i1, kp1, "i1"));
    ATTSLAM_RETURN_IF_ERROR(check(matches[m].i2, kp2, "i2"));
  }
  return Status::Ok();
}

}  // namespace

std::string_view TwoViewModelName(TwoViewModel model) {
  constexpr std::string_view kNames[] = {"none", "homography", "fundamental"};
  return kNames[static_cast<int>(model)];
}

std::string_view TwoViewFailureName(TwoViewFailure failure) {
  constexpr std::string_view kNames[] = {"none",          "too_few_matches",  "no_inliers",
                                         "pure_rotation", "no_triangulation", "too_few_triangulated",
                                         "ambiguous",     "low_parallax"};
  return kNames[static_cast<int>(failure)];
}

Status TwoViewOptions::Validate() const {
  if (!(ransac_iterations > 0)) return Bad("ransac_iterations", "> 0", ransac_iterations);
  if (!(sigma > 0.0 && std::isfinite(sigma))) return Bad("sigma", "> 0 and finite", sigma);
  if (!(min_parallax_deg >= 0.0 && min_parallax_deg < 90.0)) {
    return Bad("min_parallax_deg", "in [0, 90)", min_parallax_deg);
  }
  if (!(min_triangulated >= 0)) return Bad("min_triangulated", ">= 0", min_triangulated);
  if (!(h_score_ratio >= 0.0 && h_score_ratio <= 1.0)) return Bad("h_score_ratio", "in [0, 1]", h_score_ratio);
  if (!(f_first_ratio >= 0.0 && f_first_ratio <= h_score_ratio)) {
    return Bad("f_first_ratio", "in [0, h_score_ratio]", f_first_ratio);
  }
  return Status::Ok();
}

Result<TwoViewResult> InitializeTwoView(const TwoViewOptions& options, const Eigen::Matrix3d& K,
                                        std::span<const Eigen::Vector2d> kp1, std::span<const Eigen::Vector2d> kp2,
                                        std::span<const TwoViewMatch> matches) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  ATTSLAM_RETURN_IF_ERROR(ValidateInput(K, kp1, kp2, matches));

  const int n = static_cast<int>(matches.size());
  TwoViewResult result;
  result.points_c1.assign(matches.size(), Vector3d::Zero());
  result.triangulated.assign(matches.size(), false);
  if (n < kSampleSize) {
    result.failure = TwoViewFailure::kTooFewMatches;
    result.message = "too few matches: " + std::to_string(n) + ", need at least " + std::to_string(kSampleSize);
    return result;
  }

  Correspondences c;
  c.x1.reserve(matches.size());
  c.x2.reserve(matches.size());
  for (const TwoViewMatch& m : matches) {
    c.x1.push_back(kp1[static_cast<std::size_t>(m.i1)]);
    c.x2.push_back(kp2[static_cast<std::size_t>(m.i2)]);
  }
  Correspondences cn;
  const Matrix3d T1 = Normalise(c.x1, &cn.x1);
  const Matrix3d T2 = Normalise(c.x2, &cn.x2);
  const Matrix3d T2inv = T2.inverse();
  const std::vector<Sample> samples = DrawSamples(n, options.ransac_iterations, options.seed);
  const double inv_sigma2 = 1.0 / (options.sigma * options.sigma);

  ModelFit h, f;
  const auto to_pixels_h = [&](const Matrix3d& Hn) -> Matrix3d { return T2inv * Hn * T1; };
  const auto to_pixels_f = [&](const Matrix3d& Fn) -> Matrix3d { return T2.transpose() * Fn * T1; };
  const auto score_h = [&](const Matrix3d& H21, std::vector<char>& in) {
    return ScoreHomography(H21, c, inv_sigma2, &in);
  };
  const auto score_f = [&](const Matrix3d& F21, std::vector<char>& in) {
    return ScoreFundamental(F21, c, inv_sigma2, &in);
  };
  const auto find_h = [&] {
    h = BestModel(samples, cn, SolveHomography<SampleSystem>, to_pixels_h, score_h);
    if (options.refit_inliers) RefitOnInliers(cn, SolveHomography<InlierSystem>, to_pixels_h, score_h, &h);
  };
  const auto find_f = [&] {
    f = BestModel(samples, cn, SolveFundamental<SampleSystem>, to_pixels_f, score_f);
    if (options.refit_inliers) RefitOnInliers(cn, SolveFundamental<InlierSystem>, to_pixels_f, score_f, &f);
  };
  if (options.parallel) {
    tbb::parallel_invoke(find_h, find_f);
  } else {
    find_h();
    find_f();
  }
  result.score_h = h.score;
  result.score_f = f.score;
  if (!(h.score + f.score > 0.0)) {
    result.failure = TwoViewFailure::kNoInliers;
    result.message =
        "neither a homography nor a fundamental matrix has an inlier among " + std::to_string(n) + " matches";
    return result;
  }

  const double ratio = h.score / (h.score + f.score);
  bool use_h = ratio > options.h_score_ratio;
  Reconstruction rec = use_h ? ReconstructHomography(h, K, c, options) : ReconstructFundamental(f, K, c, options);
  std::string tried =
      std::string(use_h ? "homography" : "fundamental") + " (S_H / (S_H + S_F) = " + Num(ratio) + "): " + rec.message;
  if (!rec.ok && !use_h && ratio > options.f_first_ratio) {  // both fit about equally: H after F
    use_h = true;
    rec = ReconstructHomography(h, K, c, options);
    tried += "; then homography: " + rec.message;
  }
  result.parallax_deg = rec.check.parallax_deg;
  if (!rec.ok) {
    result.failure = rec.failure;
    result.message = std::move(tried);
    return result;
  }
  result.model = use_h ? TwoViewModel::kHomography : TwoViewModel::kFundamental;
  result.T_c2_c1 = SE3d(rec.motion.R21, rec.motion.t21);
  for (int i = 0; i < n; ++i) {
    if (!rec.check.triangulated[i]) continue;
    result.points_c1[i] = rec.check.points[i];
    result.triangulated[i] = true;
    ++result.num_triangulated;
  }
  return result;
}

}  // namespace attslam::geometry
