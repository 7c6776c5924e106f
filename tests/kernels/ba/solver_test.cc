// End-to-end behaviour of Solve / ClassifyOutliers / RunLocalBundleAdjustment: recovery of known cameras and
// points, low-weight corrupted observations, outlier classification on the unweighted chi^2, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "kernels/ba/bundle_adjuster.h"
#include "tests/kernels/ba/ba_test_util.h"

namespace attslam::kernels::ba {
namespace {

using testing::CentreError;
using testing::RotationError;

struct PoseErrors {
  double max_rotation = 0.0, max_centre = 0.0, median_point = 0.0;
};

PoseErrors Errors(const Problem& estimate, const Problem& reference) {
  PoseErrors e;
  for (std::size_t c = 0; c < estimate.cameras.size(); ++c) {
    e.max_rotation = std::max(e.max_rotation, RotationError(estimate.cameras[c], reference.cameras[c]));
    e.max_centre = std::max(e.max_centre, CentreError(estimate.cameras[c], reference.cameras[c]));
  }
  std::vector<double> d;
  for (std::size_t j = 0; j < estimate.points.size(); ++j) {
    d.push_back((estimate.points[j].p_w - reference.points[j].p_w).norm());
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  e.median_point = d[d.size() / 2];
  return e;
}

SyntheticOptions LocalWindow(std::uint64_t seed) {
  SyntheticOptions o;
  o.num_free_cameras = 10;
  o.num_fixed_cameras = 5;
  o.num_points = 600;
  o.seed = seed;
  return o;
}

TEST(BaSolver, RecoversExactPosesAndPointsFromNoiseFreeObservations) {
  for (CameraModel model : {CameraModel::kPinhole, CameraModel::kBal}) {
    SyntheticOptions o = LocalWindow(3);
    o.model = model;
    o.pixel_noise = 0.0;
    SyntheticProblem sp = MakeSyntheticProblem(o);
    SolverOptions so;
    so.max_iterations = 100;
    so.function_tolerance = 1e-14;  // run to the exact minimum
    so.parameter_tolerance = 1e-14;
    Result<SolverSummary> s = Solve(so, &sp.initial);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_TRUE(s->converged()) << s->message;
    EXPECT_LT(s->final_cost, 1e-12 * s->initial_cost);
    const PoseErrors e = Errors(sp.initial, sp.truth);
    EXPECT_LT(e.max_rotation, 1e-7);
    EXPECT_LT(e.max_centre, 1e-6);
    EXPECT_LT(e.median_point, 1e-6);
  }
}

TEST(BaSolver, RecoversPosesFromNoisyObservations) {
  SyntheticOptions o = LocalWindow(4);
  o.pixel_noise = 0.5;
  SyntheticProblem sp = MakeSyntheticProblem(o);
  const PoseErrors before = Errors(sp.initial, sp.truth);
  Result<SolverSummary> s = Solve(SolverOptions{}, &sp.initial);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->converged()) << s->message;
  const PoseErrors after = Errors(sp.initial, sp.truth);
  // Cameras are well determined; far points are not (depth error ~ z^2 sigma / (f b)): they only improve.
  EXPECT_LT(after.max_rotation, 2e-3);
  EXPECT_LT(after.max_centre, 1e-2);
  EXPECT_LT(after.max_centre, 0.3 * before.max_centre);
  EXPECT_LT(after.median_point, 0.9 * before.median_point);
  // At the minimum E[w info |r|^2] = w * 2 * 0.5^2 per observation, less the share the fit absorbs
  // (parameters / residuals); the cost is half the sum.
  double weight_sum = 0.0;
  for (const Observation& ob : sp.initial.observations) weight_sum += ob.weight;
  const double residuals = 2.0 * static_cast<double>(sp.initial.observations.size());
  const double absorbed = (6.0 * o.num_free_cameras + 3.0 * o.num_points) / residuals;
  EXPECT_NEAR(s->final_cost / (0.5 * weight_sum * 2.0 * 0.25 * (1.0 - absorbed)), 1.0, 0.15);
}

TEST(BaSolver, FollowsTheHighWeightObservations) {
  SyntheticOptions o = LocalWindow(5);
  o.pixel_noise = 0.3;
  o.min_weight = 1.0;
  o.corrupted_fraction = 0.25;
  o.corrupted_pixels = 30.0;
  const SyntheticProblem sp = MakeSyntheticProblem(o);

  Problem clean = sp.initial, weighted = sp.initial, unweighted = sp.initial;
  for (std::size_t i = 0; i < sp.corrupted.size(); ++i) {
    if (!sp.corrupted[i]) continue;
    clean.observations[i].outlier = true;
    weighted.observations[i].weight = 1e-3;  // a low-saliency region
  }
  SolverOptions so;
  so.max_iterations = 100;
  ASSERT_TRUE(Solve(so, &clean).ok());
  ASSERT_TRUE(Solve(so, &weighted).ok());
  ASSERT_TRUE(Solve(so, &unweighted).ok());
  const PoseErrors w = Errors(weighted, clean), u = Errors(unweighted, clean);
  EXPECT_LT(w.max_centre, 5e-3);
  EXPECT_LT(w.max_centre, 0.1 * u.max_centre) << "weighted " << w.max_centre << " unweighted " << u.max_centre;
  EXPECT_LT(w.max_rotation, 0.1 * u.max_rotation);

  // Classification on the unweighted chi^2 still finds the corrupted observations although their weight made
  // their weighted chi^2 small; the weighted chi^2 would have let almost all of them through.
  int weighted_chi2_flags = 0;
  for (std::size_t i = 0; i < sp.corrupted.size(); ++i) {
    if (!sp.corrupted[i]) continue;
    const Observation& ob = weighted.observations[i];
    Eigen::Vector2d r;
    PinholeModel::Residual(CameraState::From(weighted.cameras[ob.camera]), weighted.points[ob.point].p_w, ob.uv, &r);
    weighted_chi2_flags += ob.weight * ob.information * r.squaredNorm() > 5.991 ? 1 : 0;
  }
  ClassifyOutliers(5.991, &weighted);
  int found = 0, corrupted = 0, false_alarms = 0, clean_count = 0;
  for (std::size_t i = 0; i < sp.corrupted.size(); ++i) {
    if (sp.corrupted[i]) {
      ++corrupted;
      found += weighted.observations[i].outlier ? 1 : 0;
    } else {
      ++clean_count;
      false_alarms += weighted.observations[i].outlier ? 1 : 0;
    }
  }
  EXPECT_GE(found, 0.97 * corrupted);
  EXPECT_LT(false_alarms, 0.08 * clean_count);
  EXPECT_LT(weighted_chi2_flags, 0.1 * corrupted);
}

TEST(BaSolver, LocalBundleAdjustmentScheduleRejectsOutliers) {
  SyntheticOptions o = LocalWindow(6);
  o.num_points = 2000;
  o.corrupted_fraction = 0.1;
  const SyntheticProblem sp = MakeSyntheticProblem(o);
  Problem p = sp.initial;
  Result<LocalBaSummary> s = RunLocalBundleAdjustment(LocalBaOptions{}, &p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_LE(s->first.iterations, 5);
  EXPECT_LE(s->second.iterations, 10);
  int found = 0, corrupted = 0;
  for (std::size_t i = 0; i < sp.corrupted.size(); ++i) {
    if (!sp.corrupted[i]) continue;
    ++corrupted;
    found += p.observations[i].outlier ? 1 : 0;
  }
  EXPECT_GE(found, 0.95 * corrupted);
  // As close to the truth as a full solve on the clean observations alone (within noise).
  Problem clean = sp.initial;
  for (std::size_t i = 0; i < sp.corrupted.size(); ++i) clean.observations[i].outlier = sp.corrupted[i] != 0;
  SolverOptions full;
  full.max_iterations = 100;
  ASSERT_TRUE(Solve(full, &clean).ok());
  const PoseErrors e = Errors(p, sp.truth), floor = Errors(clean, sp.truth), start = Errors(sp.initial, sp.truth);
  EXPECT_LT(e.max_centre, 1.5 * floor.max_centre + 2e-3) << "clean solve " << floor.max_centre;
  EXPECT_LT(e.max_rotation, 1.5 * floor.max_rotation + 2e-4) << "clean solve " << floor.max_rotation;
  EXPECT_LT(e.max_centre, 0.5 * start.max_centre);
}

TEST(BaSolver, ThreadsAndSolversAgree) {
  SyntheticOptions o = LocalWindow(7);
  o.corrupted_fraction = 0.05;
  const SyntheticProblem sp = MakeSyntheticProblem(o);
  SolverOptions base;
  base.huber_delta = std::sqrt(5.991);
  Problem a = sp.initial;
  const double cost = Solve(base, &a)->final_cost;
  for (int threads : {1, 2}) {
    for (LinearSolverType linear : {LinearSolverType::kDense, LinearSolverType::kCholmod}) {
      SolverOptions so = base;
      so.num_threads = threads;
      so.linear_solver = linear;
      Problem b = sp.initial;
      Result<SolverSummary> s = Solve(so, &b);
      ASSERT_TRUE(s.ok());
      EXPECT_EQ(s->linear_solver_used, linear);
      EXPECT_NEAR(s->final_cost, cost, 1e-7 * cost);
    }
  }
}

TEST(BaSolver, NoFreeParametersIsAClearError) {
  Problem p = testing::SmallProblem(CameraModel::kPinhole, 3, 1, 10, 1);
  for (Camera& c : p.cameras) c.fixed = true;
  for (Point& pt : p.points) pt.fixed = true;
  Result<SolverSummary> s = Solve(SolverOptions{}, &p);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("no free parameters"), std::string::npos) << s.status().message();
}

TEST(BaSolver, BadObservationsAndOptionsNameTheElement) {
  Problem p = testing::SmallProblem(CameraModel::kPinhole, 3, 1, 10, 1);
  p.observations[4].uv.x() = std::numeric_limits<double>::quiet_NaN();
  Result<SolverSummary> s = Solve(SolverOptions{}, &p);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("observation 4"), std::string::npos) << s.status().message();

  Problem q = testing::SmallProblem(CameraModel::kPinhole, 3, 1, 10, 1);
  q.observations[2].camera = 99;
  s = Solve(SolverOptions{}, &q);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("camera index 99 out of range"), std::string::npos) << s.status().message();

  SolverOptions bad;
  bad.num_threads = 0;
  s = Solve(bad, &q);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("SolverOptions.num_threads"), std::string::npos) << s.status().message();
}

TEST(BaSolver, PointAtTheCameraCentreIsANumericalError) {
  Problem p = testing::SmallProblem(CameraModel::kPinhole, 3, 1, 10, 1);
  const Observation& ob = p.observations[0];
  const Camera& c = p.cameras[ob.camera];
  p.points[ob.point].p_w = -(c.q_c_w.conjugate() * c.t_c_w);  // the camera centre: depth 0
  Result<SolverSummary> s = Solve(SolverOptions{}, &p);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kNumerical);
  EXPECT_NE(s.status().message().find("not finite"), std::string::npos) << s.status().message();
}

TEST(BaSolver, NotPositiveDefiniteIsATerminationNotACrash) {
  // A free camera without observations and no floor on the LM diagonal: its block of S is exactly zero.
  Problem p = testing::SmallProblem(CameraModel::kPinhole, 3, 2, 20, 2);
  Camera lonely = p.cameras[3];
  p.cameras.push_back(lonely);
  SolverOptions so;
  so.min_lm_diagonal = 0.0;
  const Problem before = p;
  Result<SolverSummary> s = Solve(so, &p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->termination, Termination::kNumericalFailure);
  EXPECT_NE(s->message.find("not positive definite"), std::string::npos) << s->message;
  EXPECT_EQ(s->final_cost, s->initial_cost);
  for (std::size_t c = 0; c < p.cameras.size(); ++c) {
    EXPECT_TRUE(p.cameras[c].t_c_w.isApprox(before.cameras[c].t_c_w));
  }
}

TEST(BaSolver, ReusedBundleAdjusterGivesTheSameResultsAsAFreshOne) {
  // The workspace keeps its buffers between solves and does not clear them: results must not depend on what was
  // solved before (a larger problem, another residual type, another thread count, another layout).
  SyntheticOptions small = LocalWindow(8), large = LocalWindow(9);
  small.num_points = 150;
  large.num_points = 900;
  SyntheticOptions bal = small;
  bal.model = CameraModel::kBal;
  const Problem problems[3] = {MakeSyntheticProblem(large).initial, MakeSyntheticProblem(bal).initial,
                               MakeSyntheticProblem(small).initial};
  BundleAdjuster reused;
  for (int round = 0; round < 2; ++round) {
    for (int i = 0; i < 3; ++i) {
      SolverOptions so;
      so.huber_delta = 1.5;
      so.num_threads = 1 + (i + round) % 2;
      so.linear_solver = (i + round) % 2 == 0 ? LinearSolverType::kDense : LinearSolverType::kCholmod;
      Problem a = problems[i], b = problems[i];
      Result<SolverSummary> fresh = Solve(so, &a);
      Result<SolverSummary> again = reused.Solve(so, &b);
      ASSERT_TRUE(fresh.ok() && again.ok());
      EXPECT_NEAR(again->final_cost, fresh->final_cost, 1e-9 * fresh->final_cost) << "problem " << i;
      EXPECT_EQ(again->iterations, fresh->iterations);
      for (std::size_t c = 0; c < a.cameras.size(); ++c) {
        EXPECT_LT((a.cameras[c].t_c_w - b.cameras[c].t_c_w).norm(), 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace attslam::kernels::ba
