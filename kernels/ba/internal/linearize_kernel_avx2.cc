// The pinhole linearisation kernel compiled for avx2 (+FMA; this file alone gets -mavx2 -mfma). See
// linearize_kernel.h for the math and the layouts.
//
// Linearisation: four observations of one point at a time, one per lane (the point X is common to all of them,
// the cameras differ). Each lane's packed camera (16 doubles) and observation record are loaded as rows and
// transposed 4 x 4 into per-quantity vectors, the projection, Huber weight and Jacobians are evaluated lane-wise
// (the same formulas as linearize_kernel_impl.h, contracted to FMAs), and J_c, J_p are transposed back into the
// per-observation row-major layout. V_j = sum P' P and g_j = sum P' r_w are summed per lane and reduced across
// lanes once per point. A point's last group may have 1-3 observations: the missing lanes repeat lane 0's camera
// and record (finite arithmetic, nothing read out of range) with sw = 0, so they add nothing to V_j and g_j, and
// their cost and outputs are dropped. The Huber's square roots run only for a group with a lane beyond delta.
// Besides FMA contraction, only the summation order differs from the scalar reference (lanes, then across
// lanes), which the tests bound at 1e-12 relative.
//
// Evaluation: the scalar source with an intrinsic back-substitution (linearize_kernel_impl.h; its one-observation
// LinearizePinholePoints is compiled here too but not dispatched to).
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "kernels/ba/internal/linearize_kernel.h"
#include "kernels/ba/internal/schur_kernel.h"

namespace attslam::kernels::ba::internal {
namespace avx2_impl {
#include "kernels/ba/internal/linearize_kernel_impl.h"

// The record fields read as two pairs: (u, v) and (info_weight, sqrt_info_weight).
static_assert(offsetof(ObservationRecord, v) == offsetof(ObservationRecord, u) + sizeof(double));
static_assert(offsetof(ObservationRecord, sqrt_info_weight) ==
              offsetof(ObservationRecord, info_weight) + sizeof(double));

// In-register 4 x 4 transpose: rows r0..r3 (one per lane) become columns (one per quantity), in place.
inline void Transpose4(__m256d& r0, __m256d& r1, __m256d& r2, __m256d& r3) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1);  // r0[0] r1[0] r0[2] r1[2]
  const __m256d t1 = _mm256_unpackhi_pd(r0, r1);  // r0[1] r1[1] r0[3] r1[3]
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3);
  const __m256d t3 = _mm256_unpackhi_pd(r2, r3);
  r0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  r1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  r2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  r3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// One lane's 12 J_c entries (3 x 4 doubles) and 6 J_p entries (4 + 2).
inline void StoreRows12(double* p, __m256d a, __m256d b, __m256d c) {
  _mm256_storeu_pd(p, a);
  _mm256_storeu_pd(p + 4, b);
  _mm256_storeu_pd(p + 8, c);
}
inline void StoreRows6(double* p, __m256d a, __m256d b) {
  _mm256_storeu_pd(p, a);
  _mm_storeu_pd(p + 4, _mm256_castpd256_pd128(b));
}

// (a0 + a1 + a2 + a3, b..., c..., d...) of four vectors: the per-point reduction across lanes.
inline __m256d LaneSums4(__m256d a, __m256d b, __m256d c, __m256d d) {
  const __m256d h0 = _mm256_hadd_pd(a, b);  // a01 b01 a23 b23
  const __m256d h1 = _mm256_hadd_pd(c, d);  // c01 d01 c23 d23
  return _mm256_add_pd(_mm256_permute2f128_pd(h0, h1, 0x20), _mm256_permute2f128_pd(h0, h1, 0x31));
}

double LinearizePinholePoints4(const PinholeLinearizeInput& in, int begin, int end) {
  const double delta = in.huber_delta;
  const bool huber = delta > 0.0;
  const __m256d vdelta = _mm256_set1_pd(delta), vdelta2 = _mm256_set1_pd(delta * delta);
  const __m256d two_delta = _mm256_set1_pd(2.0 * delta), one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
  const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
  __m256d cost = zero;
  for (int j = begin; j < end; ++j) {
    const char role = in.point_role[j];
    if (role == kPointSkip) continue;
    const bool pfree = role == kPointEliminate;
    const __m256d X0 = _mm256_broadcast_sd(in.points + 3 * static_cast<std::int64_t>(j));
    const __m256d X1 = _mm256_broadcast_sd(in.points + 3 * static_cast<std::int64_t>(j) + 1);
    const __m256d X2 = _mm256_broadcast_sd(in.points + 3 * static_cast<std::int64_t>(j) + 2);
    __m256d v00 = zero, v01 = zero, v02 = zero, v11 = zero, v12 = zero, v22 = zero, g0 = zero, g1 = zero, g2 = zero;
    const int oe = in.point_begin[j + 1];
    for (int k = in.point_begin[j]; k < oe; k += 4) {
      const int n = oe - k < 4 ? oe - k : 4;  // valid lanes
      const ObservationRecord* rec[4];
      const double* cam[4];
      for (int l = 0; l < 4; ++l) {
        rec[l] = in.obs + k + (l < n ? l : 0);
        cam[l] = in.cameras + kPackedPinholeCamera * rec[l]->camera;
      }
      // Cameras: R (9), t (3), fx fy cx cy, one vector per quantity.
      __m256d R0 = _mm256_loadu_pd(cam[0]), R1 = _mm256_loadu_pd(cam[1]), R2 = _mm256_loadu_pd(cam[2]),
              R3 = _mm256_loadu_pd(cam[3]);
      Transpose4(R0, R1, R2, R3);
      __m256d R4 = _mm256_loadu_pd(cam[0] + 4), R5 = _mm256_loadu_pd(cam[1] + 4), R6 = _mm256_loadu_pd(cam[2] + 4),
              R7 = _mm256_loadu_pd(cam[3] + 4);
      Transpose4(R4, R5, R6, R7);
      __m256d R8 = _mm256_loadu_pd(cam[0] + 8), t0 = _mm256_loadu_pd(cam[1] + 8), t1 = _mm256_loadu_pd(cam[2] + 8),
              t2 = _mm256_loadu_pd(cam[3] + 8);
      Transpose4(R8, t0, t1, t2);
      __m256d fx = _mm256_loadu_pd(cam[0] + 12), fy = _mm256_loadu_pd(cam[1] + 12), cx = _mm256_loadu_pd(cam[2] + 12),
              cy = _mm256_loadu_pd(cam[3] + 12);
      Transpose4(fx, fy, cx, cy);
      // Records: (u, v) and (w info, sqrt(w info)) of lanes (0, 2) and (1, 3) paired, then split.
      const __m256d uv02 =
          _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&rec[0]->u)), _mm_loadu_pd(&rec[2]->u), 1);
      const __m256d uv13 =
          _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&rec[1]->u)), _mm_loadu_pd(&rec[3]->u), 1);
      const __m256d w02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&rec[0]->info_weight)),
                                               _mm_loadu_pd(&rec[2]->info_weight), 1);
      const __m256d w13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&rec[1]->info_weight)),
                                               _mm_loadu_pd(&rec[3]->info_weight), 1);
      const __m256d u = _mm256_unpacklo_pd(uv02, uv13), v = _mm256_unpackhi_pd(uv02, uv13);
      const __m256d iw = _mm256_unpacklo_pd(w02, w13), siw = _mm256_unpackhi_pd(w02, w13);
      const __m256d valid = _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(n), lane));

      // p = R X + t,  e = (fx x/z + cx, fy y/z + cy) - uv,  s = w info |e|^2
      const __m256d px = _mm256_fmadd_pd(R2, X2, _mm256_fmadd_pd(R1, X1, _mm256_fmadd_pd(R0, X0, t0)));
      const __m256d py = _mm256_fmadd_pd(R5, X2, _mm256_fmadd_pd(R4, X1, _mm256_fmadd_pd(R3, X0, t1)));
      const __m256d pz = _mm256_fmadd_pd(R8, X2, _mm256_fmadd_pd(R7, X1, _mm256_fmadd_pd(R6, X0, t2)));
      const __m256d iz = _mm256_div_pd(one, pz);
      const __m256d xz = _mm256_mul_pd(px, iz), yz = _mm256_mul_pd(py, iz);
      const __m256d e0 = _mm256_sub_pd(_mm256_fmadd_pd(fx, xz, cx), u);
      const __m256d e1 = _mm256_sub_pd(_mm256_fmadd_pd(fy, yz, cy), v);
      const __m256d s = _mm256_mul_pd(iw, _mm256_fmadd_pd(e1, e1, _mm256_mul_pd(e0, e0)));
      // Huber: rho = s, sqrt(rho') = 1 for s <= delta^2; rho = 2 delta sqrt(s) - delta^2, sqrt(rho') =
      // sqrt(delta / sqrt(s)) beyond. The blend keeps the quadratic lanes' (possibly infinite) other branch out.
      // Most groups are quadratic in every lane: the two square roots and the division (a long latency chain
      // ahead of every Jacobian entry) run only when some lane is beyond delta or NaN.
      __m256d sw = siw, rho = s;
      const __m256d quadratic = _mm256_cmp_pd(s, vdelta2, _CMP_LE_OQ);
      if (huber && _mm256_movemask_pd(quadratic) != 0xF) {
        const __m256d rs = _mm256_sqrt_pd(s);
        const __m256d robust = _mm256_sqrt_pd(_mm256_div_pd(vdelta, rs));
        sw = _mm256_mul_pd(siw, _mm256_blendv_pd(robust, one, quadratic));
        rho = _mm256_blendv_pd(_mm256_fmsub_pd(two_delta, rs, vdelta2), s, quadratic);
      }
      cost = _mm256_add_pd(cost, _mm256_and_pd(rho, valid));
      sw = _mm256_and_pd(sw, valid);  // missing lanes: zero Jacobians and residuals
      // A = sw [fx/z  0  -fx x/z^2 ;  0  fy/z  -fy y/z^2]
      const __m256d swiz = _mm256_mul_pd(sw, iz);
      const __m256d a00 = _mm256_mul_pd(swiz, fx), a11 = _mm256_mul_pd(swiz, fy);
      const __m256d a02 = _mm256_sub_pd(zero, _mm256_mul_pd(a00, xz)),
                    a12 = _mm256_sub_pd(zero, _mm256_mul_pd(a11, yz));
      const __m256d r0 = _mm256_mul_pd(sw, e0), r1 = _mm256_mul_pd(sw, e1);

      // r: lanes (l, l + 1) are 4 consecutive doubles.
      {
        const __m256d lo = _mm256_unpacklo_pd(r0, r1), hi = _mm256_unpackhi_pd(r0, r1);  // (0, 2), (1, 3)
        const __m256d r01 = _mm256_permute2f128_pd(lo, hi, 0x20), r23 = _mm256_permute2f128_pd(lo, hi, 0x31);
        double* rp = in.r + 2 * static_cast<std::int64_t>(k);
        if (n >= 2) {
          _mm256_storeu_pd(rp, r01);
        } else {
          _mm_storeu_pd(rp, _mm256_castpd256_pd128(r01));
        }
        if (n == 4) {
          _mm256_storeu_pd(rp + 4, r23);
        } else if (n == 3) {
          _mm_storeu_pd(rp + 4, _mm256_castpd256_pd128(r23));
        }
      }
      if (pfree) {
        // P = A R; V += P' P, g += P' r_w (per lane)
        __m256d p0 = _mm256_fmadd_pd(a02, R6, _mm256_mul_pd(a00, R0));
        __m256d p1 = _mm256_fmadd_pd(a02, R7, _mm256_mul_pd(a00, R1));
        __m256d p2 = _mm256_fmadd_pd(a02, R8, _mm256_mul_pd(a00, R2));
        __m256d p3 = _mm256_fmadd_pd(a12, R6, _mm256_mul_pd(a11, R3));
        __m256d p4 = _mm256_fmadd_pd(a12, R7, _mm256_mul_pd(a11, R4));
        __m256d p5 = _mm256_fmadd_pd(a12, R8, _mm256_mul_pd(a11, R5));
        v00 = _mm256_fmadd_pd(p3, p3, _mm256_fmadd_pd(p0, p0, v00));
        v01 = _mm256_fmadd_pd(p3, p4, _mm256_fmadd_pd(p0, p1, v01));
        v02 = _mm256_fmadd_pd(p3, p5, _mm256_fmadd_pd(p0, p2, v02));
        v11 = _mm256_fmadd_pd(p4, p4, _mm256_fmadd_pd(p1, p1, v11));
        v12 = _mm256_fmadd_pd(p4, p5, _mm256_fmadd_pd(p1, p2, v12));
        v22 = _mm256_fmadd_pd(p5, p5, _mm256_fmadd_pd(p2, p2, v22));
        g0 = _mm256_fmadd_pd(p3, r1, _mm256_fmadd_pd(p0, r0, g0));
        g1 = _mm256_fmadd_pd(p4, r1, _mm256_fmadd_pd(p1, r0, g1));
        g2 = _mm256_fmadd_pd(p5, r1, _mm256_fmadd_pd(p2, r0, g2));
        // J_p rows (p0 p1 p2), (p3 p4 p5) per lane: 6 consecutive doubles.
        __m256d p6 = zero, p7 = zero;
        Transpose4(p0, p1, p2, p3);  // lane l: p0..p3
        Transpose4(p4, p5, p6, p7);  // lane l: p4 p5 (0 0)
        double* P = in.jp + 6 * static_cast<std::int64_t>(k);
        StoreRows6(P, p0, p4);
        if (n > 1) StoreRows6(P + 6, p1, p5);
        if (n > 2) StoreRows6(P + 12, p2, p6);
        if (n > 3) StoreRows6(P + 18, p3, p7);
      }
      // J_c rows [a_0, p x a_0], [a_1, p x a_1] with a_0 = (a00, 0, a02), a_1 = (0, a11, a12); lane-major.
      {
        __m256d c0 = a00, c1 = zero, c2 = a02, c3 = _mm256_mul_pd(py, a02);
        __m256d c4 = _mm256_fmsub_pd(pz, a00, _mm256_mul_pd(px, a02));
        __m256d c5 = _mm256_sub_pd(zero, _mm256_mul_pd(py, a00));
        __m256d c6 = zero, c7 = a11;
        __m256d c8 = a12, c9 = _mm256_fmsub_pd(py, a12, _mm256_mul_pd(pz, a11));
        __m256d c10 = _mm256_sub_pd(zero, _mm256_mul_pd(px, a12)), c11 = _mm256_mul_pd(px, a11);
        Transpose4(c0, c1, c2, c3);
        Transpose4(c4, c5, c6, c7);
        Transpose4(c8, c9, c10, c11);
        // Lane l's row pair is (c_l, c_{4+l}, c_{8+l}); a fixed camera's lane writes no J_c.
        const int* blk = in.obs_block + k;
        double* jc = in.jc + 12 * static_cast<std::int64_t>(k);
        if (blk[0] >= 0) StoreRows12(jc, c0, c4, c8);
        if (n > 1 && blk[1] >= 0) StoreRows12(jc + 12, c1, c5, c9);
        if (n > 2 && blk[2] >= 0) StoreRows12(jc + 24, c2, c6, c10);
        if (n > 3 && blk[3] >= 0) StoreRows12(jc + 36, c3, c7, c11);
      }
    }
    double* V = in.v + 9 * static_cast<std::int64_t>(j);
    double* g = in.gp + 3 * static_cast<std::int64_t>(j);
    if (!pfree) {  // a fixed point's V and g are zero (as in the scalar build)
      for (int i = 0; i < 9; ++i) V[i] = 0.0;
      g[0] = g[1] = g[2] = 0.0;
      continue;
    }
    const __m256d s0 = LaneSums4(v00, v01, v02, v11);  // V00 V01 V02 V11
    const __m256d s1 = LaneSums4(v12, v22, g0, g1);    // V12 V22 g0 g1
    const __m256d s2 = LaneSums4(g2, zero, zero, zero);
    double a[12];
    _mm256_storeu_pd(a, s0);
    _mm256_storeu_pd(a + 4, s1);
    _mm256_storeu_pd(a + 8, s2);
    V[0] = a[0], V[1] = a[1], V[2] = a[2], V[3] = a[1], V[4] = a[3], V[5] = a[4], V[6] = a[2], V[7] = a[4], V[8] = a[5];
    g[0] = a[6], g[1] = a[7], g[2] = a[8];
  }
  double c4[4];
  _mm256_storeu_pd(c4, cost);
  return (c4[0] + c4[1]) + (c4[2] + c4[3]);
}

}  // namespace avx2_impl

double f64_linearize_pinhole__avx2(const PinholeLinearizeInput& in, int begin, int end) {
  return avx2_impl::LinearizePinholePoints4(in, begin, end);
}
PinholeEvaluateSums f64_evaluate_pinhole__avx2(const PinholeEvaluateInput& in, int begin, int end) {
  return avx2_impl::EvaluatePinholePoints(in, begin, end);
}

}  // namespace attslam::kernels::ba::internal
