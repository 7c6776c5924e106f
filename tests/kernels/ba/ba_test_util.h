// Helpers of the kernels/ba tests: small random problems and a dense reference of the normal equations built
// without the Schur complement, from the residual types' analytic Jacobians (which jacobian_test.cc checks
// against central differences).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/problem.h"
#include "kernels/ba/synthetic_problem.h"

namespace attslam::kernels::ba::testing {

// A small problem with some fixed cameras and points, random weights and octaves.
inline Problem SmallProblem(CameraModel model, int free_cameras, int fixed_cameras, int points, std::uint64_t seed,
                            int fixed_points = 0) {
  SyntheticOptions o;
  o.model = model;
  o.num_free_cameras = free_cameras;
  o.num_fixed_cameras = fixed_cameras;
  o.num_points = points;
  o.min_views = 2;
  o.max_views = free_cameras + fixed_cameras;
  o.seed = seed;
  Problem p = MakeSyntheticProblem(o).initial;
  for (int j = 0; j < fixed_points && j < points; ++j) p.points[3 * j % points].fixed = true;
  return p;
}

// The dense Jacobian (weighted by sqrt(w info rho'(s)), IRLS) and residual of the active observations. Columns:
// free cameras in index order (C each), then the free points with at least `min_views` active observations.
struct DenseSystem {
  Eigen::MatrixXd J;
  Eigen::VectorXd r;
  int camera_dim = 0;
};

inline double HuberWeight(double s, double delta) {
  return delta <= 0.0 || s <= delta * delta ? 1.0 : delta / std::sqrt(s);
}

template <class Model>
DenseSystem BuildDenseSystemWith(const Problem& p, double huber_delta, int min_views) {
  const int C = Model::kCamDim;
  std::vector<int> cam_col(p.cameras.size(), -1), pt_col(p.points.size(), -1), views(p.points.size(), 0);
  for (const Observation& o : p.observations) views[o.point] += o.outlier ? 0 : 1;
  int cols = 0;
  for (std::size_t c = 0; c < p.cameras.size(); ++c) {
    if (!p.cameras[c].fixed) {
      cam_col[c] = cols;
      cols += C;
    }
  }
  DenseSystem d;
  d.camera_dim = cols;
  for (std::size_t j = 0; j < p.points.size(); ++j) {
    if (!p.points[j].fixed && views[j] >= std::max(1, min_views)) {
      pt_col[j] = cols;
      cols += 3;
    }
  }
  int rows = 0;
  for (const Observation& o : p.observations) rows += o.outlier ? 0 : 2;
  d.J = Eigen::MatrixXd::Zero(rows, cols);
  d.r = Eigen::VectorXd::Zero(rows);
  int row = 0;
  for (const Observation& o : p.observations) {
    if (o.outlier) continue;
    if (!p.points[o.point].fixed && views[o.point] < min_views) continue;  // marginal mode drops them
    Eigen::Vector2d r;
    typename Model::CameraJacobian jc;
    Eigen::Matrix<double, 2, 3> jp;
    Model::Linearize(CameraState::From(p.cameras[o.camera]), p.points[o.point].p_w, o.uv, &r, &jc, &jp);
    const double iw = o.information * o.weight;
    const double sw = std::sqrt(iw * HuberWeight(iw * r.squaredNorm(), huber_delta));
    d.r.segment<2>(row) = sw * r;
    if (cam_col[o.camera] >= 0) d.J.block(row, cam_col[o.camera], 2, C) = sw * jc;
    if (pt_col[o.point] >= 0) d.J.block(row, pt_col[o.point], 2, 3) = sw * jp;
    row += 2;
  }
  d.J.conservativeResize(row, cols);
  d.r.conservativeResize(row);
  return d;
}

inline DenseSystem BuildDenseSystem(const Problem& p, double huber_delta, int min_views = 1) {
  return p.model == CameraModel::kPinhole ? BuildDenseSystemWith<PinholeModel>(p, huber_delta, min_views)
                                          : BuildDenseSystemWith<BalModel>(p, huber_delta, min_views);
}

// The LM step (H + clamp(diag H) / radius) x = -g of the full normal equations, no Schur complement.
inline Eigen::VectorXd DenseDampedStep(const DenseSystem& d, double radius, double min_diag = 1e-6,
                                       double max_diag = 1e32) {
  Eigen::MatrixXd H = d.J.transpose() * d.J;
  const Eigen::VectorXd g = d.J.transpose() * d.r;
  for (Eigen::Index i = 0; i < H.rows(); ++i) H(i, i) += std::clamp(H(i, i), min_diag, max_diag) / radius;
  return H.ldlt().solve(-g);
}

// Relative difference |a - b| / |b|.
inline double RelativeError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

// Rotation and translation error of camera poses T_c_w (pinhole or BAL) against a reference.
inline double RotationError(const Camera& a, const Camera& b) {
  return a.q_c_w.angularDistance(b.q_c_w);
}
inline double CentreError(const Camera& a, const Camera& b) {
  const Eigen::Vector3d ca = -(a.q_c_w.conjugate() * a.t_c_w), cb = -(b.q_c_w.conjugate() * b.t_c_w);
  return (ca - cb).norm();
}

}  // namespace attslam::kernels::ba::testing
