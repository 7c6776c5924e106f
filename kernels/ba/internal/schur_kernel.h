// The per-point Schur elimination kernels: the hot loop of every LM iteration.
//
// For a point j with damped information V = V_j + D_j, gradient g_j and free-camera observations a, b, ... with
// weighted Jacobians J_a (2 x C, camera) and P_a (2 x 3, point):
//   G_a = P_a V^-1                               (2 x 3)
//   S_aa += J_a' (I - G_a P_a') J_a              (upper triangle only)
//   S_ab -= J_a' (G_a P_b') J_b      a < b       (the 2 x 2 core G_a P_b' makes it a rank-2 update)
//   wq_a += J_a' (P_a V^-1 g_j),  gc_a += J_a' r_a,  diag(U)_a += column norms of J_a
// which is S = U - W V^-1 W' with W_a = J_a' P_a, written in residual space: the inner dimension of each block
// product is 2 (the residual) instead of 3 (the point), and no C x 3 W block is formed. A fixed point adds only
// J_a' J_a. Plain loops over compile-time sizes, no Eigen: the same source (schur_kernel_impl.h) is compiled once
// per ISA, each copy in its own namespace, so no template instance is shared between ISAs. For C = 6 (the local
// BA) the AVX2 build has intrinsic paths (DiagonalTerms; FreeTermsOfPoint6 in schur_kernel_point6_avx2.h) that
// keep J_a' N and the point's -J_a' G_a columns in registers and take every scalar as a broadcast load.
//
// Layouts: J_a row-major 2 x C (row 0, then row 1), P_a row-major 2 x 3, V row-major 3 x 3 (symmetric); S blocks
// column-major with leading dimension ld (kernels/ba/internal/structure.h).
#pragma once

#include <cstdint>

#include "kernels/ba/internal/linearize_kernel.h"
#include "kernels/common/isa.h"

namespace attslam::kernels::ba::internal {

// How a point takes part in one elimination.
enum PointRole : char {
  kPointSkip = 0,       // not in the system (unobserved; marginal mode: seen once)
  kPointFixed = 1,      // constant: its observations add J' J to their cameras only
  kPointEliminate = 2,  // free: eliminated
};

struct SchurInput {
  int cam_dim = 0;                   // C (used by the dynamic kernel; the fixed ones know it)
  const int* point_begin = nullptr;  // observations of point j: [point_begin[j], point_begin[j + 1])
  const int* obs_block = nullptr;    // free camera block of each observation, -1 when the camera is fixed
  const char* point_role = nullptr;  // PointRole per point
  const double* jc = nullptr;        // 2 C per observation
  const double* jp = nullptr;        // 6 per observation
  const double* r = nullptr;         // 2 per observation
  const double* v = nullptr;         // 9 per point (undamped)
  const double* gp = nullptr;        // 3 per point
  double inv_radius = 0.0;           // LM damping D = clamp(diag V, lo, hi) * inv_radius
  double min_diagonal = 0.0, max_diagonal = 0.0;
  bool dense = true;
  std::int64_t ld = 0;                        // leading dimension of S blocks
  const std::int64_t* diag_offset = nullptr;  // sparse layout
  const std::int64_t* pair_begin = nullptr;   // sparse layout
  const std::int64_t* pair_offset = nullptr;  // sparse layout
};

struct SchurOutput {
  double* values = nullptr;  // S of this thread
  double* wq = nullptr;
  double* gc = nullptr;
  double* u_diag = nullptr;
  double* vinv = nullptr;        // 9 per point: (V + D)^-1, written for eliminated points (shared, disjoint)
  double* dpd = nullptr;         // 3 per point: D, written for eliminated points (shared, disjoint)
  double* scratch = nullptr;     // kSchurScratchPerObservation per observation of the largest point
  int* scratch_index = nullptr;  // 2 per observation of the largest point
};

// Doubles of SchurOutput::scratch per observation: G_a (6; the AVX2 C = 6 path packs P_a, J_a, G_a and the block's
// offset of each free-camera observation into a record of 32).
inline constexpr int kSchurScratchPerObservation = 32;

// Eliminates points [begin, end); returns a point whose V + D is not positive definite (its terms are left out),
// or -1.
using SchurEliminateFn = int (*)(const SchurInput& in, int begin, int end, const SchurOutput& out);

int f64_schur_eliminate_2x3x6__scalar(const SchurInput& in, int begin, int end, const SchurOutput& out);
int f64_schur_eliminate_2x3x9__scalar(const SchurInput& in, int begin, int end, const SchurOutput& out);
int f64_schur_eliminate_2x3xn__scalar(const SchurInput& in, int begin, int end, const SchurOutput& out);
#if defined(__x86_64__)
int f64_schur_eliminate_2x3x6__avx2(const SchurInput& in, int begin, int end, const SchurOutput& out);
int f64_schur_eliminate_2x3x9__avx2(const SchurInput& in, int begin, int end, const SchurOutput& out);
int f64_schur_eliminate_2x3xn__avx2(const SchurInput& in, int begin, int end, const SchurOutput& out);
#endif

struct SchurKernels {
  Isa isa = Isa::kScalar;
  SchurEliminateFn c6 = &f64_schur_eliminate_2x3x6__scalar;
  SchurEliminateFn c9 = &f64_schur_eliminate_2x3x9__scalar;
  SchurEliminateFn dynamic = &f64_schur_eliminate_2x3xn__scalar;
  LinearizePinholeFn linearize_pinhole = &f64_linearize_pinhole__scalar;  // linearize_kernel.h
  EvaluatePinholeFn evaluate_pinhole = &f64_evaluate_pinhole__scalar;
};

// The kernels of `isa` (must be supported by this CPU): the eliminations and the pinhole linearisation. Float
// kernels: the ISA variants agree with the scalar reference to rounding (FMA contraction), 1e-12 relative on S and
// on the linearisation in the tests.
SchurKernels SelectSchurKernels(Isa isa);

}  // namespace attslam::kernels::ba::internal
