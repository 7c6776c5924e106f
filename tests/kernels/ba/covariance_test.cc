// Marginal covariances of camera blocks from the reduced system equal the blocks of the inverse of the full
// (undamped) normal equations; the log-determinants come from the factors.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "kernels/ba/bundle_adjuster.h"
#include "tests/kernels/ba/ba_test_util.h"

namespace attslam::kernels::ba {
namespace {

double LogDet(const Eigen::MatrixXd& m) {  // of a symmetric positive definite matrix, without overflow
  const Eigen::LLT<Eigen::MatrixXd> llt(m);
  EXPECT_EQ(llt.info(), Eigen::Success);
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

void ExpectCovariancesMatchDenseInverse(const Problem& p, double huber) {
  // Points seen once carry no camera information once marginalised; the dense reference drops them as well.
  const testing::DenseSystem d = testing::BuildDenseSystem(p, huber, /*min_views=*/2);
  const Eigen::MatrixXd H = d.J.transpose() * d.J;
  const Eigen::MatrixXd full_inverse = H.inverse();
  const int C = CameraBlockSize(p.model);
  std::vector<int> cameras;
  std::vector<int> offset(p.cameras.size(), -1);
  int o = 0;
  for (std::size_t c = 0; c < p.cameras.size(); ++c) {
    if (p.cameras[c].fixed) continue;
    cameras.push_back(static_cast<int>(c));
    offset[c] = o;
    o += C;
  }
  // log |S| = log |H| - sum_j log |V_j| (the determinant of a Schur complement).
  const Eigen::MatrixXd V = H.bottomRightCorner(H.rows() - d.camera_dim, H.cols() - d.camera_dim);
  const double log_det_S = LogDet(H) - LogDet(V);
  for (LinearSolverType linear : {LinearSolverType::kDense, LinearSolverType::kCholmod}) {
    SolverOptions so;
    so.huber_delta = huber;
    so.linear_solver = linear;
    Result<MarginalCovariances> mc = ComputeMarginalCovariances(so, p, cameras);
    ASSERT_TRUE(mc.ok()) << mc.status().ToString();
    ASSERT_EQ(mc->blocks.size(), cameras.size());
    for (const MarginalCovariance& b : mc->blocks) {
      const Eigen::MatrixXd expected = full_inverse.block(offset[b.camera], offset[b.camera], C, C);
      EXPECT_LT((b.covariance - expected).norm(), 1e-8 * expected.norm()) << "camera " << b.camera;
      EXPECT_NEAR(b.log_det, LogDet(expected), 1e-7 * std::abs(b.log_det) + 1e-8);
    }
    EXPECT_NEAR(mc->log_det_information, log_det_S, 1e-7 * std::abs(log_det_S));
  }
}

TEST(BaCovariance, PinholeMatchesBlocksOfTheFullInverse) {
  Problem p = testing::SmallProblem(CameraModel::kPinhole, 4, 2, 40, 21);
  // A point seen only once: it must not change anything.
  Observation single = p.observations[0];
  p.points.push_back(Point{p.points[single.point].p_w + Eigen::Vector3d(0.1, 0.0, 0.0), false});
  single.point = static_cast<int>(p.points.size()) - 1;
  p.observations.push_back(single);
  ExpectCovariancesMatchDenseInverse(p, 0.0);
  ExpectCovariancesMatchDenseInverse(p, 1.0);  // with IRLS weights
}

TEST(BaCovariance, BalMatchesBlocksOfTheFullInverse) {
  const Problem p = testing::SmallProblem(CameraModel::kBal, 3, 2, 40, 22);
  ExpectCovariancesMatchDenseInverse(p, 0.0);
}

TEST(BaCovariance, SingularSystemIsANumericalError) {
  Problem p = testing::SmallProblem(CameraModel::kPinhole, 3, 2, 20, 23);
  p.cameras.push_back(p.cameras[3]);  // a free camera with no observation: its block of S is zero
  const int lonely = static_cast<int>(p.cameras.size()) - 1;
  for (LinearSolverType linear : {LinearSolverType::kDense, LinearSolverType::kCholmod}) {
    SolverOptions so;
    so.linear_solver = linear;
    Result<MarginalCovariances> mc = ComputeMarginalCovariances(so, p, {lonely});
    ASSERT_FALSE(mc.ok());
    EXPECT_EQ(mc.status().code(), StatusCode::kNumerical);
    EXPECT_NE(mc.status().message().find("not positive definite"), std::string::npos) << mc.status().message();
  }
  EXPECT_FALSE(ComputeMarginalCovariances(SolverOptions{}, p, {0}).ok());   // fixed camera
  EXPECT_FALSE(ComputeMarginalCovariances(SolverOptions{}, p, {99}).ok());  // no such camera
}

}  // namespace
}  // namespace attslam::kernels::ba
