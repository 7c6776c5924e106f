// The pinhole linearisation kernel (kernels/ba/internal/linearize_kernel.h): its scalar build against
// PinholeModel::LinearizeScaled with the Huber weight (1e-12 relative), and every ISA build this CPU runs against
// the scalar one (1e-12 relative: they differ by FMA contraction and, in the AVX2 build's four-lane sums of V_j
// and g_j, by summation order; every group remainder, with and without the Huber), on a problem with fixed
// cameras, fixed points, saliency weights and corrupted observations in the Huber's linear part; the same for the
// candidate evaluation (back-substitution, candidate cost, model decrease) against a direct computation; and the
// C = 6 Schur elimination kernel of every ISA against the scalar one (1e-12 relative).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/internal/linearize_kernel.h"
#include "kernels/ba/internal/linearized_problem.h"
#include "kernels/ba/internal/schur_kernel.h"
#include "kernels/ba/internal/structure.h"
#include "kernels/ba/synthetic_problem.h"

namespace attslam::kernels::ba::internal {
namespace {

struct Output {
  std::vector<double> jc, jp, r, v, gp;
  double cost = 0.0;  // the kernel's sum of rho at the linearisation point
};

struct Fixture {
  Problem problem;
  Structure s;
  std::vector<int> obs_block;
  std::vector<char> role;
  std::vector<double> cameras;
  std::vector<double> points;
  double huber = std::sqrt(5.991);

  // Seven cameras: a point's observations fit two of the AVX2 kernel's groups of four; `many_views` (13 cameras,
  // up to 12 views) gives points with three groups.
  explicit Fixture(bool many_views = false) {
    SyntheticOptions o;
    o.num_free_cameras = many_views ? 10 : 5;
    o.num_fixed_cameras = many_views ? 3 : 2;
    o.num_points = 120;
    o.max_views = many_views ? 12 : 7;
    o.corrupted_fraction = 0.15;
    o.seed = 23;
    problem = MakeSyntheticProblem(o).initial;
    for (int j = 0; j < 120; j += 9) problem.points[j].fixed = true;
    BuildStructure(problem, false, &s);
    for (const ObservationRecord& rec : s.obs) obs_block.push_back(s.cam_block[rec.camera]);
    for (int j = 0; j < static_cast<int>(problem.points.size()); ++j) {
      const bool observed = s.point_begin[j + 1] > s.point_begin[j];
      role.push_back(!observed ? kPointSkip : (s.point_free[j] ? kPointEliminate : kPointFixed));
    }
    for (const Camera& c : problem.cameras) {
      const CameraState cs = CameraState::From(c);
      for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) cameras.push_back(cs.R(r, k));
      }
      for (int i = 0; i < 3; ++i) cameras.push_back(cs.t[i]);
      for (int i = 0; i < 4; ++i) cameras.push_back(cs.k[i]);
    }
    for (const Point& p : problem.points) {
      for (int i = 0; i < 3; ++i) points.push_back(p.p_w[i]);
    }
  }

  // Linearises every point, in two ranges as the chunked elimination calls the kernel, or only the points
  // [begin, end) when a range is given.
  Output Run(LinearizePinholeFn fn, int begin = -1, int end = -1) const {
    const std::size_t n_obs = s.obs.size(), n_pts = problem.points.size();
    Output out;
    // NaN-filled: entries the kernel must not write stay NaN in both builds and compare equal below.
    const double nan = std::nan("");
    out.jc.assign(n_obs * 12, nan);
    out.jp.assign(n_obs * 6, nan);
    out.r.assign(n_obs * 2, nan);
    out.v.assign(n_pts * 9, nan);
    out.gp.assign(n_pts * 3, nan);
    PinholeLinearizeInput in;
    in.point_begin = s.point_begin.data();
    in.obs = s.obs.data();
    in.obs_block = obs_block.data();
    in.point_role = role.data();
    in.cameras = cameras.data();
    in.points = points.data();
    in.huber_delta = huber;
    in.jc = out.jc.data();
    in.jp = out.jp.data();
    in.r = out.r.data();
    in.v = out.v.data();
    in.gp = out.gp.data();
    if (begin >= 0) {
      out.cost = fn(in, begin, end);
      return out;
    }
    out.cost = fn(in, 0, static_cast<int>(n_pts) / 2);
    out.cost += fn(in, static_cast<int>(n_pts) / 2, static_cast<int>(n_pts));
    return out;
  }
};

// max |a - b| / max |b| over the entries both wrote; an entry written by only one of them counts as infinite.
double RelativeDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) && std::isnan(b[i])) continue;
    diff = std::max(diff, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  return scale > 0.0 ? diff / scale : diff;
}

TEST(BaLinearizeKernel, ScalarMatchesPinholeModelWithHuber) {
  const Fixture f;
  const Output out = f.Run(&f64_linearize_pinhole__scalar);
  const Robust robust{f.huber};
  int in_linear_part = 0;
  double jc_err = 0.0, jp_err = 0.0, r_err = 0.0, scale_j = 0.0, scale_r = 0.0;
  for (int j = 0; j < static_cast<int>(f.problem.points.size()); ++j) {
    if (f.role[j] == kPointSkip) continue;
    for (int k = f.s.point_begin[j]; k < f.s.point_begin[j + 1]; ++k) {
      const ObservationRecord& rec = f.s.obs[k];
      double sw = 0.0;
      const auto weight = [&](const Eigen::Vector2d& r) {
        const double s = rec.info_weight * r.squaredNorm();
        in_linear_part += s > f.huber * f.huber ? 1 : 0;
        sw = rec.sqrt_info_weight * robust.SqrtWeight(s);
        return sw;
      };
      Eigen::Vector2d r;
      double jc[12], jp[6];
      PinholeModel::LinearizeScaled(CameraState::From(f.problem.cameras[rec.camera]), f.problem.points[j].p_w,
                                    Eigen::Vector2d(rec.u, rec.v), weight, &r, jc, jp);
      for (int i = 0; i < 2; ++i) {
        r_err = std::max(r_err, std::abs(out.r[2 * k + i] - sw * r[i]));
        scale_r = std::max(scale_r, std::abs(sw * r[i]));
      }
      if (f.obs_block[k] >= 0) {
        for (int i = 0; i < 12; ++i) jc_err = std::max(jc_err, std::abs(out.jc[12 * k + i] - jc[i]));
        for (int i = 0; i < 12; ++i) scale_j = std::max(scale_j, std::abs(jc[i]));
      } else {
        for (int i = 0; i < 12; ++i) EXPECT_TRUE(std::isnan(out.jc[12 * k + i])) << "fixed camera, observation " << k;
      }
      if (f.role[j] == kPointEliminate) {
        for (int i = 0; i < 6; ++i) jp_err = std::max(jp_err, std::abs(out.jp[6 * k + i] - jp[i]));
      } else {
        for (int i = 0; i < 6; ++i) EXPECT_TRUE(std::isnan(out.jp[6 * k + i])) << "fixed point, observation " << k;
      }
    }
  }
  EXPECT_GT(in_linear_part, 10);  // the robust weight is exercised
  EXPECT_LT(jc_err, 1e-12 * scale_j);
  EXPECT_LT(jp_err, 1e-12 * scale_j);
  EXPECT_LT(r_err, 1e-12 * scale_r);
  // V_j = P' P and g_j = P' r of one eliminated point, recomputed.
  for (int j = 0; j < static_cast<int>(f.problem.points.size()); ++j) {
    if (f.role[j] != kPointEliminate) continue;
    Eigen::Matrix3d V = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int k = f.s.point_begin[j]; k < f.s.point_begin[j + 1]; ++k) {
      const Eigen::Map<const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> P(&out.jp[6 * k]);
      V += P.transpose() * P;
      g += P.transpose() * Eigen::Map<const Eigen::Vector2d>(&out.r[2 * k]);
    }
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Vk(&out.v[9 * j]);
    EXPECT_LT((Vk - V).cwiseAbs().maxCoeff(), 1e-12 * V.cwiseAbs().maxCoeff()) << "point " << j;
    EXPECT_LT((Eigen::Map<const Eigen::Vector3d>(&out.gp[3 * j]) - g).cwiseAbs().maxCoeff(),
              1e-12 * std::max(1.0, g.cwiseAbs().maxCoeff()))
        << "point " << j;
  }
}

TEST(BaLinearizeKernel, EveryIsaMatchesScalar) {
  const Fixture f;
  const Output ref = f.Run(&f64_linearize_pinhole__scalar);
  for (Isa isa : SupportedIsas()) {
    const Output out = f.Run(SelectSchurKernels(isa).linearize_pinhole);
    EXPECT_LT(RelativeDifference(out.jc, ref.jc), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(out.jp, ref.jp), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(out.r, ref.r), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(out.v, ref.v), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(out.gp, ref.gp), 1e-12) << IsaName(isa);
    EXPECT_NEAR(out.cost, ref.cost, 1e-12 * ref.cost) << IsaName(isa);
  }
}

// The AVX2 build linearises four observations of a point at a time: every remainder (1-3 observations left
// over), points with up to three groups, no robust kernel as well as the Huber, and a range boundary inside the
// point array (two calls) must give the scalar results, with nothing written for the entries a build must not
// write (NaN-initialised: fixed cameras' J_c, fixed points' J_p).
TEST(BaLinearizeKernel, EveryIsaMatchesScalarOnEveryGroupRemainder) {
  Fixture f(true);
  int remainders[4] = {0, 0, 0, 0};
  int largest = 0;
  for (int j = 0; j < static_cast<int>(f.problem.points.size()); ++j) {
    const int n = f.s.point_begin[j + 1] - f.s.point_begin[j];
    if (n > 0) ++remainders[n % 4];
    largest = std::max(largest, n);
  }
  for (int r = 0; r < 4; ++r) ASSERT_GT(remainders[r], 0) << "no point with " << r << " observations mod 4";
  ASSERT_GT(largest, 8);
  for (const double huber : {std::sqrt(5.991), 0.0}) {
    f.huber = huber;
    const Output ref = f.Run(&f64_linearize_pinhole__scalar);
    for (Isa isa : SupportedIsas()) {
      const Output out = f.Run(SelectSchurKernels(isa).linearize_pinhole);
      for (std::size_t i = 0; i < ref.jc.size(); ++i) {
        ASSERT_EQ(std::isnan(out.jc[i]), std::isnan(ref.jc[i])) << IsaName(isa) << " jc entry " << i;
      }
      for (std::size_t i = 0; i < ref.jp.size(); ++i) {
        ASSERT_EQ(std::isnan(out.jp[i]), std::isnan(ref.jp[i])) << IsaName(isa) << " jp entry " << i;
      }
      EXPECT_LT(RelativeDifference(out.jc, ref.jc), 1e-12) << IsaName(isa) << " huber " << huber;
      EXPECT_LT(RelativeDifference(out.jp, ref.jp), 1e-12) << IsaName(isa) << " huber " << huber;
      EXPECT_LT(RelativeDifference(out.r, ref.r), 1e-12) << IsaName(isa) << " huber " << huber;
      EXPECT_LT(RelativeDifference(out.v, ref.v), 1e-12) << IsaName(isa) << " huber " << huber;
      EXPECT_LT(RelativeDifference(out.gp, ref.gp), 1e-12) << IsaName(isa) << " huber " << huber;
      EXPECT_NEAR(out.cost, ref.cost, 1e-12 * ref.cost) << IsaName(isa) << " huber " << huber;
    }
  }
}

// A range of points writes only its own observations' and points' entries (the groups of four of the AVX2
// build stop at the point's last observation): the rest stays NaN. One point of each remainder mod 4.
TEST(BaLinearizeKernel, RangeWritesOnlyItsOwnEntries) {
  const Fixture f(true);
  const int n_pts = static_cast<int>(f.problem.points.size());
  for (int remainder = 0; remainder < 4; ++remainder) {
    int point = -1;
    for (int j = 1; j + 1 < n_pts && point < 0; ++j) {
      const int n = f.s.point_begin[j + 1] - f.s.point_begin[j];
      if (n > 0 && n % 4 == remainder && f.role[j] == kPointEliminate) point = j;
    }
    ASSERT_GE(point, 0) << "no free point with " << remainder << " observations mod 4";
    const int ob = f.s.point_begin[point], oe = f.s.point_begin[point + 1];
    for (Isa isa : SupportedIsas()) {
      const Output out = f.Run(SelectSchurKernels(isa).linearize_pinhole, point, point + 1);
      const std::vector<double>&jc = out.jc, &jp = out.jp, &r = out.r, &v = out.v, &gp = out.gp;
      for (int k = 0; k < static_cast<int>(f.s.obs.size()); ++k) {
        const bool inside = k >= ob && k < oe;
        EXPECT_EQ(std::isnan(r[2 * k]), !inside) << IsaName(isa) << " observation " << k;
        EXPECT_EQ(std::isnan(r[2 * k + 1]), !inside) << IsaName(isa) << " observation " << k;
        bool jp_written = false, jc_written = false;
        for (int i = 0; i < 6; ++i) jp_written = jp_written || !std::isnan(jp[6 * k + i]);
        for (int i = 0; i < 12; ++i) jc_written = jc_written || !std::isnan(jc[12 * k + i]);
        EXPECT_EQ(jp_written, inside) << IsaName(isa) << " observation " << k;
        EXPECT_EQ(jc_written, inside && f.obs_block[k] >= 0) << IsaName(isa) << " observation " << k;
      }
      for (int j = 0; j < n_pts; ++j) {
        EXPECT_EQ(std::isnan(v[9 * j]), j != point) << IsaName(isa) << " point " << j;
        EXPECT_EQ(std::isnan(gp[3 * j]), j != point) << IsaName(isa) << " point " << j;
      }
    }
  }
}

// The cost the linearisation returns (BlockProblem takes it as the candidate's cost) is sum rho at X.
TEST(BaLinearizeKernel, ReturnedCostIsTheRobustCostAtX) {
  const Fixture f;
  const Robust robust{f.huber};
  double cost = 0.0;
  int in_linear_part = 0;
  for (const ObservationRecord& rec : f.s.obs) {
    Eigen::Vector2d r;
    PinholeModel::Residual(CameraState::From(f.problem.cameras[rec.camera]), f.problem.points[rec.point].p_w,
                           Eigen::Vector2d(rec.u, rec.v), &r);
    const double s = rec.info_weight * r.squaredNorm();
    in_linear_part += s > f.huber * f.huber ? 1 : 0;
    cost += robust.Rho(s);
  }
  ASSERT_GT(in_linear_part, 0);  // both branches of the Huber are taken
  for (Isa isa : SupportedIsas()) {
    EXPECT_NEAR(f.Run(SelectSchurKernels(isa).linearize_pinhole).cost, cost, 1e-12 * cost) << IsaName(isa);
  }
}

// The candidate step of the linearisation above with (V_j + I)^-1, D_j = 1 and a fixed camera step.
struct Evaluation {
  PinholeEvaluateSums sums;
  std::vector<double> dp, cand;
};

Evaluation Evaluate(const Fixture& f, const Output& lin, const std::vector<double>& vinv, const std::vector<double>& dc,
                    EvaluatePinholeFn fn, bool skip_cost = false) {
  const std::size_t n_pts = f.problem.points.size();
  Evaluation e;
  e.dp.assign(3 * n_pts, std::nan(""));
  e.cand.assign(3 * n_pts, std::nan(""));
  const std::vector<double> dpd(3 * n_pts, 1.0);
  PinholeEvaluateInput in;
  in.point_begin = f.s.point_begin.data();
  in.obs = f.s.obs.data();
  in.obs_block = f.obs_block.data();
  in.point_role = f.role.data();
  in.cameras = f.cameras.data();
  in.points = f.points.data();
  in.jc = lin.jc.data();
  in.jp = lin.jp.data();
  in.gp = lin.gp.data();
  in.vinv = vinv.data();
  in.dpd = dpd.data();
  in.dc = dc.data();
  in.huber_delta = f.huber;
  in.dp = e.dp.data();
  in.cand_points = e.cand.data();
  in.skip_cost = skip_cost;
  const PinholeEvaluateSums a = fn(in, 0, static_cast<int>(n_pts) / 3);
  const PinholeEvaluateSums b = fn(in, static_cast<int>(n_pts) / 3, static_cast<int>(n_pts));
  e.sums.cost = a.cost + b.cost;
  e.sums.twice_decrease = a.twice_decrease + b.twice_decrease;
  return e;
}

TEST(BaLinearizeKernel, EvaluationMatchesDirectComputationOnEveryIsa) {
  const Fixture f;
  const Output lin = f.Run(&f64_linearize_pinhole__scalar);
  const std::size_t n_pts = f.problem.points.size();
  std::vector<double> vinv(9 * n_pts, 0.0);
  for (std::size_t j = 0; j < n_pts; ++j) {
    if (f.role[j] != kPointEliminate) continue;
    const Eigen::Matrix3d V = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&lin.v[9 * j]);
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Vi(&vinv[9 * j]);
    Vi = (V + Eigen::Matrix3d::Identity()).inverse();
  }
  std::vector<double> dc(6 * f.s.block_camera.size());
  for (std::size_t i = 0; i < dc.size(); ++i) dc[i] = 1e-3 * std::sin(1.0 + static_cast<double>(i));
  const Evaluation ref = Evaluate(f, lin, vinv, dc, &f64_evaluate_pinhole__scalar);

  // Direct: dp_j = -(V_j + I)^-1 (g_j + sum_a P_a' J_a dc_a), cost at the cameras (unchanged here) and X + dp.
  const Robust robust{f.huber};
  double cost = 0.0, twice_decrease = 0.0, dp_err = 0.0, dp_scale = 0.0;
  for (int j = 0; j < static_cast<int>(n_pts); ++j) {
    if (f.role[j] == kPointSkip) continue;
    Eigen::Vector3d X = f.problem.points[j].p_w;
    if (f.role[j] == kPointEliminate) {
      Eigen::Vector3d acc = Eigen::Map<const Eigen::Vector3d>(&lin.gp[3 * j]);
      for (int k = f.s.point_begin[j]; k < f.s.point_begin[j + 1]; ++k) {
        if (f.obs_block[k] < 0) continue;
        const Eigen::Map<const Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> J(&lin.jc[12 * k]);
        const Eigen::Map<const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> P(&lin.jp[6 * k]);
        acc += P.transpose() * (J * Eigen::Map<const Eigen::Matrix<double, 6, 1>>(&dc[6 * f.obs_block[k]]));
      }
      const Eigen::Vector3d dp = -Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&vinv[9 * j]) * acc;
      for (int i = 0; i < 3; ++i) {
        dp_err = std::max(dp_err, std::abs(ref.dp[3 * j + i] - dp[i]));
        dp_scale = std::max(dp_scale, std::abs(dp[i]));
        EXPECT_EQ(ref.cand[3 * j + i], X[i] + ref.dp[3 * j + i]);
      }
      twice_decrease += dp.dot(-Eigen::Map<const Eigen::Vector3d>(&lin.gp[3 * j]) + dp);
      X += dp;
    }
    for (int k = f.s.point_begin[j]; k < f.s.point_begin[j + 1]; ++k) {
      const ObservationRecord& rec = f.s.obs[k];
      Eigen::Vector2d r;
      PinholeModel::Residual(CameraState::From(f.problem.cameras[rec.camera]), X, Eigen::Vector2d(rec.u, rec.v), &r);
      cost += robust.Rho(rec.info_weight * r.squaredNorm());
    }
  }
  ASSERT_GT(dp_scale, 0.0);
  EXPECT_LT(dp_err, 1e-12 * dp_scale);
  EXPECT_NEAR(ref.sums.cost, cost, 1e-12 * cost);
  EXPECT_NEAR(ref.sums.twice_decrease, twice_decrease, 1e-10 * std::abs(twice_decrease));

  for (Isa isa : SupportedIsas()) {
    const Evaluation e = Evaluate(f, lin, vinv, dc, SelectSchurKernels(isa).evaluate_pinhole);
    EXPECT_NEAR(e.sums.cost, ref.sums.cost, 1e-12 * ref.sums.cost) << IsaName(isa);
    EXPECT_NEAR(e.sums.twice_decrease, ref.sums.twice_decrease, 1e-12 * std::abs(ref.sums.twice_decrease))
        << IsaName(isa);
    EXPECT_LT(RelativeDifference(e.dp, ref.dp), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(e.cand, ref.cand), 1e-12) << IsaName(isa);
    // Back-substitution only: the same step and decrease, no cost.
    const Evaluation b = Evaluate(f, lin, vinv, dc, SelectSchurKernels(isa).evaluate_pinhole, true);
    EXPECT_EQ(b.sums.cost, 0.0) << IsaName(isa);
    EXPECT_EQ(b.sums.twice_decrease, e.sums.twice_decrease) << IsaName(isa);
    EXPECT_EQ(RelativeDifference(b.dp, e.dp), 0.0) << IsaName(isa);
  }
}

// The C = 6 Schur elimination kernel of every ISA against the scalar one on the dense layout (1e-12 relative on
// S, wq, gc, diag(U), (V + D)^-1 and D: the AVX2 build differs by FMA contraction and summation order), with
// fixed cameras, fixed points, and two observations of one point in one camera block (a point's observation
// relabelled to its neighbour's block: the kernel sees only blocks).
struct Elimination {
  std::vector<double> values, wq, gc, ud, vinv, dpd;
  int bad = -2;
};

Elimination Eliminate(const Fixture& f, const Output& lin, const std::vector<int>& obs_block, SchurEliminateFn fn) {
  const int n_pts = static_cast<int>(f.problem.points.size());
  const int dim = 6 * static_cast<int>(f.s.block_camera.size());
  Elimination e;
  e.values.assign(static_cast<std::size_t>(dim) * dim, 0.0);
  e.wq.assign(dim, 0.0);
  e.gc.assign(dim, 0.0);
  e.ud.assign(dim, 0.0);
  e.vinv.assign(9 * n_pts, std::nan(""));
  e.dpd.assign(3 * n_pts, std::nan(""));
  std::vector<double> scratch(static_cast<std::size_t>(f.s.max_obs_per_point) * kSchurScratchPerObservation);
  std::vector<int> scratch_index(static_cast<std::size_t>(f.s.max_obs_per_point) * 2);
  SchurInput in;
  in.cam_dim = 6;
  in.point_begin = f.s.point_begin.data();
  in.obs_block = obs_block.data();
  in.point_role = f.role.data();
  in.jc = lin.jc.data();
  in.jp = lin.jp.data();
  in.r = lin.r.data();
  in.v = lin.v.data();
  in.gp = lin.gp.data();
  in.inv_radius = 1.0 / 300.0;
  in.min_diagonal = 1e-6;
  in.max_diagonal = 1e32;
  in.dense = true;
  in.ld = dim;
  SchurOutput out;
  out.values = e.values.data();
  out.wq = e.wq.data();
  out.gc = e.gc.data();
  out.u_diag = e.ud.data();
  out.vinv = e.vinv.data();
  out.dpd = e.dpd.data();
  out.scratch = scratch.data();
  out.scratch_index = scratch_index.data();
  const int a = fn(in, 0, n_pts / 2, out);
  const int b = fn(in, n_pts / 2, n_pts, out);
  e.bad = a >= 0 ? a : b;
  return e;
}

TEST(BaSchurKernel, EveryIsaMatchesScalarForSixParameterCameras) {
  const Fixture f;
  const Output lin = f.Run(&f64_linearize_pinhole__scalar);
  // Observations are point-major: relabel the second free-camera observation of some points to the block of the
  // first, so those points have two observations in one camera.
  std::vector<int> obs_block = f.obs_block;
  int relabelled = 0;
  for (int j = 0; j < static_cast<int>(f.problem.points.size()); j += 5) {
    if (f.role[j] != kPointEliminate) continue;
    int first = -1;
    for (int k = f.s.point_begin[j]; k < f.s.point_begin[j + 1]; ++k) {
      if (obs_block[k] < 0) continue;
      if (first < 0) {
        first = k;
      } else {
        obs_block[k] = obs_block[first];
        ++relabelled;
        break;
      }
    }
  }
  ASSERT_GT(relabelled, 0);
  const Elimination ref = Eliminate(f, lin, obs_block, &f64_schur_eliminate_2x3x6__scalar);
  ASSERT_EQ(ref.bad, -1);
  double off_diagonal = 0.0;  // the pair terms reached S
  const int dim = static_cast<int>(ref.wq.size());
  for (int c = 6; c < dim; ++c) off_diagonal = std::max(off_diagonal, std::abs(ref.values[c * dim]));
  ASSERT_GT(off_diagonal, 0.0);
  for (Isa isa : SupportedIsas()) {
    const Elimination e = Eliminate(f, lin, obs_block, SelectSchurKernels(isa).c6);
    EXPECT_EQ(e.bad, -1) << IsaName(isa);
    EXPECT_LT(RelativeDifference(e.values, ref.values), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(e.wq, ref.wq), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(e.gc, ref.gc), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(e.ud, ref.ud), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(e.vinv, ref.vinv), 1e-12) << IsaName(isa);
    EXPECT_LT(RelativeDifference(e.dpd, ref.dpd), 1e-12) << IsaName(isa);
  }
}

}  // namespace
}  // namespace attslam::kernels::ba::internal
