#include "bench/ba/ceres_reference.h"

#include <ceres/rotation.h>

#include <chrono>
#include <vector>

#include "kernels/ba/rotation.h"

namespace attslam::bench {
namespace {

using kernels::ba::CameraModel;

// Ceres's examples/snavely_reprojection_error.h, restated: camera = (angle-axis, t, f, k1, k2).
struct SnavelyError {
  SnavelyError(double obs_x, double obs_y) : x(obs_x), y(obs_y) {}
  template <typename T>
  bool operator()(const T* camera, const T* point, T* residuals) const {
    T p[3];
    ceres::AngleAxisRotatePoint(camera, point, p);
    p[0] += camera[3];
    p[1] += camera[4];
    p[2] += camera[5];
    const T xp = -p[0] / p[2];
    const T yp = -p[1] / p[2];
    const T r2 = xp * xp + yp * yp;
    const T distortion = T(1.0) + r2 * (camera[7] + camera[8] * r2);
    residuals[0] = camera[6] * distortion * xp - x;
    residuals[1] = camera[6] * distortion * yp - y;
    return true;
  }
  double x, y;
};

// Pinhole with fixed intrinsics, camera = (angle-axis, t), residual scaled by sqrt(w info).
struct PinholeError {
  PinholeError(double obs_u, double obs_v, double sqrt_info_weight, const double* k)
      : u(obs_u), v(obs_v), scale(sqrt_info_weight), fx(k[0]), fy(k[1]), cx(k[2]), cy(k[3]) {}
  template <typename T>
  bool operator()(const T* camera, const T* point, T* residuals) const {
    T p[3];
    ceres::AngleAxisRotatePoint(camera, point, p);
    p[0] += camera[3];
    p[1] += camera[4];
    p[2] += camera[5];
    residuals[0] = scale * (fx * p[0] / p[2] + cx - u);
    residuals[1] = scale * (fy * p[1] / p[2] + cy - v);
    return true;
  }
  double u, v, scale, fx, fy, cx, cy;
};

}  // namespace

ceres::Solver::Options MakeCeresOptions(const kernels::ba::SolverOptions& ours, ceres::LinearSolverType type) {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = type;
  o.num_threads = ours.num_threads;
  o.max_num_iterations = ours.max_iterations;
  o.function_tolerance = ours.function_tolerance;
  o.gradient_tolerance = ours.gradient_tolerance;
  o.parameter_tolerance = ours.parameter_tolerance;
  o.initial_trust_region_radius = ours.initial_trust_region_radius;
  o.max_trust_region_radius = ours.max_trust_region_radius;
  o.min_trust_region_radius = ours.min_trust_region_radius;
  o.min_relative_decrease = ours.min_relative_decrease;
  o.min_lm_diagonal = ours.min_lm_diagonal;
  o.max_lm_diagonal = ours.max_lm_diagonal;
  o.max_num_consecutive_invalid_steps = ours.max_consecutive_invalid_steps;
  o.logging_type = ceres::SILENT;
  return o;
}

CeresRun SolveWithCeres(const ceres::Solver::Options& options, double huber_delta, kernels::ba::Problem* problem) {
  const bool bal = problem->model == CameraModel::kBal;
  const int cam_size = bal ? 9 : 6;
  std::vector<double> cams(problem->cameras.size() * cam_size), pts(problem->points.size() * 3);
  for (std::size_t c = 0; c < problem->cameras.size(); ++c) {
    const auto& cam = problem->cameras[c];
    const Eigen::Vector3d aa = kernels::ba::AngleAxisFromQuaternion(cam.q_c_w);
    double* x = &cams[c * cam_size];
    for (int i = 0; i < 3; ++i) {
      x[i] = aa[i];
      x[3 + i] = cam.t_c_w[i];
      if (bal) x[6 + i] = cam.intrinsics[i];
    }
  }
  for (std::size_t j = 0; j < problem->points.size(); ++j) {
    for (int i = 0; i < 3; ++i) pts[3 * j + i] = problem->points[j].p_w[i];
  }
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(po);
  ceres::HuberLoss huber(huber_delta > 0 ? huber_delta : 1.0);
  for (const auto& o : problem->observations) {
    if (o.outlier) continue;
    ceres::CostFunction* f = nullptr;
    if (bal) {
      f = new ceres::AutoDiffCostFunction<SnavelyError, 2, 9, 3>(new SnavelyError(o.uv.x(), o.uv.y()));
    } else {
      f = new ceres::AutoDiffCostFunction<PinholeError, 2, 6, 3>(new PinholeError(
          o.uv.x(), o.uv.y(), std::sqrt(o.information * o.weight), problem->cameras[o.camera].intrinsics.data()));
    }
    cp.AddResidualBlock(f, huber_delta > 0 ? &huber : nullptr, &cams[o.camera * cam_size], &pts[3 * o.point]);
  }
  for (std::size_t c = 0; c < problem->cameras.size(); ++c) {
    if (problem->cameras[c].fixed && cp.HasParameterBlock(&cams[c * cam_size])) {
      cp.SetParameterBlockConstant(&cams[c * cam_size]);
    }
  }
  for (std::size_t j = 0; j < problem->points.size(); ++j) {
    if (problem->points[j].fixed && cp.HasParameterBlock(&pts[3 * j])) cp.SetParameterBlockConstant(&pts[3 * j]);
  }
  ceres::Solver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solve(options, &cp, &summary);
  CeresRun run;
  run.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.initial_cost = summary.initial_cost;
  run.final_cost = summary.final_cost;
  run.iterations = static_cast<int>(summary.iterations.size()) - 1;
  run.termination = summary.message;
  for (std::size_t c = 0; c < problem->cameras.size(); ++c) {
    auto& cam = problem->cameras[c];
    const double* x = &cams[c * cam_size];
    cam.q_c_w = kernels::ba::QuaternionFromAngleAxis(Eigen::Vector3d(x[0], x[1], x[2]));
    cam.t_c_w = Eigen::Vector3d(x[3], x[4], x[5]);
    if (bal) cam.intrinsics = {x[6], x[7], x[8], 0.0};
  }
  for (std::size_t j = 0; j < problem->points.size(); ++j) {
    problem->points[j].p_w = Eigen::Vector3d(pts[3 * j], pts[3 * j + 1], pts[3 * j + 2]);
  }
  return run;
}

double CeresLocalBundleAdjustment(const kernels::ba::LocalBaOptions& options, ceres::LinearSolverType type,
                                  kernels::ba::Problem* problem) {
  kernels::ba::SolverOptions first = options.solver, second = options.solver;
  first.max_iterations = options.first_iterations;
  second.max_iterations = options.second_iterations;
  double seconds = SolveWithCeres(MakeCeresOptions(first, type), options.huber_delta, problem).solve_s;
  kernels::ba::ClassifyOutliers(options.chi2_threshold, problem);
  seconds += SolveWithCeres(MakeCeresOptions(second, type), 0.0, problem).solve_s;
  kernels::ba::ClassifyOutliers(options.chi2_threshold, problem);
  return seconds;
}

}  // namespace attslam::bench
