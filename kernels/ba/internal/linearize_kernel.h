// The pinhole linearisation kernel: weighted residuals and Jacobians of every observation of a range of points,
// with the point blocks V_j = P' P and g_j = P' r. It is what BlockProblem<PinholeModel, 6> runs before each Schur
// elimination; one build per ISA, the scalar build of linearize_kernel_impl.h being the reference
// (tests/kernels/ba/linearize_kernel_test.cc: 1e-12 relative). The AVX2 linearisation is its own source, four
// observations of a point per register (linearize_kernel_avx2.cc); the AVX2 evaluation is linearize_kernel_impl.h's.
// The math is PinholeModel::LinearizeScaled's (kernels/ba/camera_models.h):
//   p = R X + t,  r = (fx x/z + cx, fy y/z + cy) - uv,  s = w info |r|^2,  sw = sqrt(w info) sqrt(rho'(s))
//   A = sw [fx/z  0  -fx x/z^2 ;  0  fy/z  -fy y/z^2],  J_c row i = [a_i, p x a_i],  P = A R,  r_w = sw r
// with Huber's rho'(s) = 1 for s <= delta^2, delta / sqrt(s) beyond (delta <= 0: no kernel).
#pragma once

#include "kernels/ba/internal/structure.h"

namespace attslam::kernels::ba::internal {

inline constexpr int kPackedPinholeCamera = 16;  // R row-major (9), t (3), fx fy cx cy

struct PinholeLinearizeInput {
  const int* point_begin = nullptr;        // observations of point j: [point_begin[j], point_begin[j + 1])
  const ObservationRecord* obs = nullptr;  // Structure::obs
  const int* obs_block = nullptr;          // free camera block per observation, -1: fixed camera (no J_c)
  const char* point_role = nullptr;        // PointRole (schur_kernel.h): skip, fixed (no P), eliminate
  const double* cameras = nullptr;         // kPackedPinholeCamera per camera
  const double* points = nullptr;          // 3 per point
  double huber_delta = 0.0;
  double* jc = nullptr;  // 12 per observation, row-major 2 x 6 (written for free cameras)
  double* jp = nullptr;  // 6 per observation, row-major 2 x 3 (written for eliminated points)
  double* r = nullptr;   // 2 per observation
  double* v = nullptr;   // 9 per point, row-major
  double* gp = nullptr;  // 3 per point
};

// Returns sum rho(s) over the observations of the points (not halved): the cost at the linearisation point, which
// lets BlockProblem linearise a candidate while it evaluates it (one pass instead of two after an accepted step).
using LinearizePinholeFn = double (*)(const PinholeLinearizeInput& in, int begin, int end);

double f64_linearize_pinhole__scalar(const PinholeLinearizeInput& in, int begin, int end);
#if defined(__x86_64__)
double f64_linearize_pinhole__avx2(const PinholeLinearizeInput& in, int begin, int end);
#endif

// The candidate x + delta of the same points: back-substitution of the eliminated points,
//   dp_j = -(V_j + D_j)^-1 (g_j + sum_a P_a' (J_a dc_a)),   X'_j = X_j + dp_j,
// and sum rho(w info |r(x + delta)|^2) over their observations at the candidate cameras, with the points' part of
// twice the model decrease, sum_j dp_j' (-g_j + D_j dp_j) (BlockProblem::EvaluateStep).
struct PinholeEvaluateInput {
  const int* point_begin = nullptr;
  const ObservationRecord* obs = nullptr;
  const int* obs_block = nullptr;
  const char* point_role = nullptr;
  const double* cameras = nullptr;  // the candidate cameras, kPackedPinholeCamera each
  const double* points = nullptr;   // X, 3 per point
  const double* jc = nullptr;       // of the linearisation (PinholeLinearizeInput's outputs)
  const double* jp = nullptr;
  const double* gp = nullptr;
  const double* vinv = nullptr;  // 9 per point, (V_j + D_j)^-1 of the elimination
  const double* dpd = nullptr;   // 3 per point, D_j
  const double* dc = nullptr;    // camera step, 6 per free block
  double huber_delta = 0.0;
  bool skip_cost = false;         // back-substitution only (cost 0): the caller linearises the candidate instead
  double* dp = nullptr;           // 3 per point, written for eliminated points
  double* cand_points = nullptr;  // 3 per point, written for eliminated points
};
struct PinholeEvaluateSums {
  double cost = 0.0;            // sum rho (not halved)
  double twice_decrease = 0.0;  // the points' part
};

using EvaluatePinholeFn = PinholeEvaluateSums (*)(const PinholeEvaluateInput& in, int begin, int end);

PinholeEvaluateSums f64_evaluate_pinhole__scalar(const PinholeEvaluateInput& in, int begin, int end);
#if defined(__x86_64__)
PinholeEvaluateSums f64_evaluate_pinhole__avx2(const PinholeEvaluateInput& in, int begin, int end);
#endif

}  // namespace attslam::kernels::ba::internal
