// The Schur-reduced LM step equals a dense solve of the full normal equations (1e-8 relative), on small random
// problems, for every path: dense and CHOLMOD reduced solvers, compiled and dynamic block sizes, 1 and 2 threads,
// with and without the robust kernel, fixed cameras and points, and two observations of a point in one camera.
#include <gtest/gtest.h>

#include "kernels/ba/bundle_adjuster.h"
#include "tests/kernels/ba/ba_test_util.h"

namespace attslam::kernels::ba {
namespace {

using testing::BuildDenseSystem;
using testing::DenseDampedStep;
using testing::RelativeError;
using testing::SmallProblem;

struct Variant {
  LinearSolverType linear;
  bool dynamic;
  int threads;
};

void ExpectStepsMatch(const Problem& p, double huber, double radius) {
  const testing::DenseSystem d = BuildDenseSystem(p, huber);
  const Eigen::VectorXd reference = DenseDampedStep(d, radius);
  ASSERT_GT(reference.norm(), 0.0);
  const Variant variants[] = {{LinearSolverType::kDense, false, 1}, {LinearSolverType::kCholmod, false, 1},
                              {LinearSolverType::kDense, true, 1},  {LinearSolverType::kCholmod, true, 2},
                              {LinearSolverType::kDense, false, 2}, {LinearSolverType::kAuto, false, 2}};
  for (const Variant& v : variants) {
    for (Isa isa : SupportedIsas()) {  // every Schur kernel build this CPU runs
      SolverOptions o;
      o.huber_delta = huber;
      o.linear_solver = v.linear;
      o.force_dynamic_block_sizes = v.dynamic;
      o.num_threads = v.threads;
      o.isa = isa;
      Result<Eigen::VectorXd> step = ComputeDampedStep(o, p, radius);
      ASSERT_TRUE(step.ok()) << step.status().ToString();
      ASSERT_EQ(step->size(), reference.size());
      EXPECT_LT(RelativeError(*step, reference), 1e-8)
          << "linear " << LinearSolverTypeName(v.linear) << " dynamic " << v.dynamic << " threads " << v.threads
          << " isa " << IsaName(isa);
    }
  }
}

TEST(BaSchur, PinholeStepEqualsDenseNormalEquations) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Problem p = SmallProblem(CameraModel::kPinhole, 5, 2, 40, seed, 4);
    ExpectStepsMatch(p, 0.0, 1e4);
    ExpectStepsMatch(p, 0.0, 1.0);  // strong damping
  }
}

TEST(BaSchur, PinholeWithHuberAndWeights) {
  // Initial errors large enough that many observations are in the Huber's linear part.
  SyntheticOptions o;
  o.num_free_cameras = 4;
  o.num_fixed_cameras = 2;
  o.num_points = 50;
  o.max_views = 6;
  o.corrupted_fraction = 0.2;
  o.seed = 11;
  const Problem p = MakeSyntheticProblem(o).initial;
  ExpectStepsMatch(p, std::sqrt(5.991), 1e3);
}

TEST(BaSchur, BalStepEqualsDenseNormalEquations) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Problem p = SmallProblem(CameraModel::kBal, 5, 1, 30, seed, 3);
    ExpectStepsMatch(p, 0.0, 1e4);
  }
}

TEST(BaSchur, BalWithNoFixedCameraIsDampedPositiveDefinite) {
  // The gauge is free (as in BAL problems solved by Ceres); the damping keeps the system definite.
  const Problem p = SmallProblem(CameraModel::kBal, 6, 0, 30, 5);
  ExpectStepsMatch(p, 0.0, 1e4);
}

TEST(BaSchur, TwoObservationsOfOnePointInOneCamera) {
  Problem p = SmallProblem(CameraModel::kPinhole, 4, 1, 20, 3);
  const int n = static_cast<int>(p.observations.size());
  for (int i = 0; i < n; i += 3) {
    Observation dup = p.observations[i];
    dup.uv += Eigen::Vector2d(0.7, -0.4);
    dup.weight = 0.5;
    p.observations.push_back(dup);
  }
  ExpectStepsMatch(p, 0.0, 1e4);
}

TEST(BaSchur, OutliersAndUnobservedPointsAreLeftOut) {
  Problem p = SmallProblem(CameraModel::kPinhole, 4, 2, 30, 9);
  for (std::size_t i = 0; i < p.observations.size(); i += 5) p.observations[i].outlier = true;
  for (Observation& o : p.observations) {
    if (o.point == 7) o.outlier = true;  // point 7 has no active observation: no step for it
  }
  ExpectStepsMatch(p, 0.0, 1e4);
}

}  // namespace
}  // namespace attslam::kernels::ba
