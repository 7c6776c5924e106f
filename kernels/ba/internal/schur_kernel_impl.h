// The per-point Schur elimination (math and layouts: schur_kernel.h). No include guard and no includes on purpose:
// each schur_kernel_<isa>.cc includes this once inside its own namespace, after <cstdint> and schur_kernel.h, so
// that every ISA gets its own instances of these templates. No std:: function is called either: an inline std
// template compiled with two instruction sets would be one symbol the linker may take from either file.

constexpr int kMaxDynamicCameraDim = 16;

// False for inf and NaN.
inline bool Finite(double x) {
  return x - x == 0.0;
}
inline double Clamp(double x, double lo, double hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

// Inverse of a symmetric 3 x 3 matrix A = [a b c; b d e; c e f] (row-major) by cofactors, after Sylvester's test
// for positive definiteness (leading minors > 0). False for an indefinite, singular or non-finite A.
inline bool InverseSpd3(const double* A, double* Ai) {
  const double a = A[0], b = A[1], c = A[2], d = A[4], e = A[5], f = A[8];
  const double c00 = d * f - e * e, c01 = c * e - b * f, c02 = b * e - c * d;
  const double minor2 = a * d - b * b;
  const double det = a * c00 + b * c01 + c * c02;
  if (!(a > 0.0) || !(minor2 > 0.0) || !(det > 0.0) || !Finite(det)) return false;
  const double s = 1.0 / det;
  const double c11 = a * f - c * c, c12 = b * c - a * e;
  Ai[0] = s * c00, Ai[1] = s * c01, Ai[2] = s * c02;
  Ai[3] = Ai[1], Ai[4] = s * c11, Ai[5] = s * c12;
  Ai[6] = Ai[2], Ai[7] = Ai[5], Ai[8] = s * minor2;
  return Finite(Ai[0] + Ai[4] + Ai[8]);
}

// A camera-sized column held in registers: C = 6 as 4 + 2 lanes, C = 9 as 4 + 4 + 1 (GCC/Clang vector
// extensions: AVX2 registers in the AVX2 build, pairs of SSE2 registers in the scalar one). Operations update in
// place and take references, so no vector type crosses a function boundary by value (the scalar build's ABI).
#if defined(__GNUC__)
#define ATTSLAM_BA_VECTOR_COLUMNS 1
typedef double V4 __attribute__((vector_size(32)));
typedef double V2 __attribute__((vector_size(16)));
template <int kC>
struct Col;
template <>
struct Col<6> {
  V4 a;
  V2 b;
  void Load(const double* p) {
    __builtin_memcpy(&a, p, sizeof(a));
    __builtin_memcpy(&b, p + 4, sizeof(b));
  }
  void Store(double* p) const {
    __builtin_memcpy(p, &a, sizeof(a));
    __builtin_memcpy(p + 4, &b, sizeof(b));
  }
  void Set(const Col& x, double s, const Col& y, double t) {  // this = s x + t y
    a = x.a * s + y.a * t;
    b = x.b * s + y.b * t;
  }
  void Add(const Col& x, double s, const Col& y, double t) {  // this += s x + t y, as two multiply-adds
    a += x.a * s;
    a += y.a * t;
    b += x.b * s;
    b += y.b * t;
  }
};
template <>
struct Col<9> {
  V4 a, b;
  double c;
  void Load(const double* p) {
    __builtin_memcpy(&a, p, sizeof(a));
    __builtin_memcpy(&b, p + 4, sizeof(b));
    c = p[8];
  }
  void Store(double* p) const {
    __builtin_memcpy(p, &a, sizeof(a));
    __builtin_memcpy(p + 4, &b, sizeof(b));
    p[8] = c;
  }
  void Set(const Col& x, double s, const Col& y, double t) {
    a = x.a * s + y.a * t;
    b = x.b * s + y.b * t;
    c = x.c * s + y.c * t;
  }
  void Add(const Col& x, double s, const Col& y, double t) {
    a += x.a * s;
    a += y.a * t;
    b += x.b * s;
    b += y.b * t;
    c += x.c * s + y.c * t;
  }
};
#endif

// S(:, j) += x0 y0[j] + x1 y1[j] for j < C: the rank-2 update every block term reduces to (S column-major, ld).
template <int kC>
inline void RankTwoUpdate(int C, const double* __restrict x0, const double* __restrict x1, const double* __restrict y0,
                          const double* __restrict y1, double* __restrict S, std::int64_t ld) {
#if defined(ATTSLAM_BA_VECTOR_COLUMNS)
  if constexpr (kC == 6 || kC == 9) {
    Col<kC> a0, a1, col;
    a0.Load(x0);
    a1.Load(x1);
    for (int j = 0; j < kC; ++j) {
      col.Load(S + j * ld);
      col.Add(a0, y0[j], a1, y1[j]);
      col.Store(S + j * ld);
    }
    return;
  }
#endif
  for (int j = 0; j < C; ++j) {
    double* col = S + j * ld;
    const double s0 = y0[j], s1 = y1[j];
    for (int i = 0; i < C; ++i) col[i] += x0[i] * s0 + x1[i] * s1;
  }
}

// The same on the upper triangle only (rows <= column), for diagonal blocks: for C = 6 the first four columns
// need only their 4-lane part, for C = 9 the first four their first and the next four their first two parts.
template <int kC>
inline void RankTwoUpdateUpper(int C, const double* __restrict x0, const double* __restrict x1,
                               const double* __restrict y0, const double* __restrict y1, double* __restrict S,
                               std::int64_t ld) {
#if defined(ATTSLAM_BA_VECTOR_COLUMNS)
  if constexpr (kC == 6) {
    V4 a0, a1, c4;
    __builtin_memcpy(&a0, x0, sizeof(a0));
    __builtin_memcpy(&a1, x1, sizeof(a1));
    for (int j = 0; j < 4; ++j) {
      double* col = S + j * ld;
      __builtin_memcpy(&c4, col, sizeof(c4));
      c4 += a0 * y0[j] + a1 * y1[j];
      __builtin_memcpy(col, &c4, sizeof(c4));
    }
    Col<6> b0, b1, col;
    b0.Load(x0);
    b1.Load(x1);
    for (int j = 4; j < 6; ++j) {
      col.Load(S + j * ld);
      col.Add(b0, y0[j], b1, y1[j]);
      col.Store(S + j * ld);
    }
    return;
  } else if constexpr (kC == 9) {
    V4 a0, a1, b0, b1, c4, d4;
    __builtin_memcpy(&a0, x0, sizeof(a0));
    __builtin_memcpy(&a1, x1, sizeof(a1));
    __builtin_memcpy(&b0, x0 + 4, sizeof(b0));
    __builtin_memcpy(&b1, x1 + 4, sizeof(b1));
    for (int j = 0; j < 8; ++j) {
      double* col = S + j * ld;
      __builtin_memcpy(&c4, col, sizeof(c4));
      c4 += a0 * y0[j] + a1 * y1[j];
      __builtin_memcpy(col, &c4, sizeof(c4));
      if (j < 4) continue;
      __builtin_memcpy(&d4, col + 4, sizeof(d4));
      d4 += b0 * y0[j] + b1 * y1[j];
      __builtin_memcpy(col + 4, &d4, sizeof(d4));
    }
    Col<9> e0, e1, col;
    e0.Load(x0);
    e1.Load(x1);
    col.Load(S + 8 * ld);
    col.Add(e0, y0[8], e1, y1[8]);
    col.Store(S + 8 * ld);
    return;
  }
#endif
  for (int j = 0; j < C; ++j) {
    double* col = S + j * ld;
    const double s0 = y0[j], s1 = y1[j];
    for (int i = 0; i <= j; ++i) col[i] += x0[i] * s0 + x1[i] * s1;
  }
}

// t0 = s00 x0 + s01 x1, t1 = s10 x0 + s11 x1 (C-vectors).
template <int kC>
inline void TwoCombinations(int C, const double* __restrict x0, const double* __restrict x1, double s00, double s01,
                            double s10, double s11, double* __restrict t0, double* __restrict t1) {
#if defined(ATTSLAM_BA_VECTOR_COLUMNS)
  if constexpr (kC == 6 || kC == 9) {
    Col<kC> a0, a1, r;
    a0.Load(x0);
    a1.Load(x1);
    r.Set(a0, s00, a1, s01);
    r.Store(t0);
    r.Set(a0, s10, a1, s11);
    r.Store(t1);
    return;
  }
#endif
  for (int c = 0; c < C; ++c) {
    t0[c] = s00 * x0[c] + s01 * x1[c];
    t1[c] = s10 * x0[c] + s11 * x1[c];
  }
}

#if defined(__AVX2__) && defined(__FMA__)
// One full 6-row column of a 6x6 block: S(:, c) += U0 y0 + U1 y1, with U0, U1 held as 4 + 2 lanes and y0, y1 the
// column's two scalars (FMA order U0 then U1). The innermost step of the 6-camera diagonal and pair updates.
inline void RankTwoColumn6(double* __restrict sc, __m256d u0a, __m128d u0b, __m256d u1a, __m128d u1b, double y0s,
                           double y1s) {
  const __m256d y0 = _mm256_set1_pd(y0s), y1 = _mm256_set1_pd(y1s);
  __m256d s4 = _mm256_loadu_pd(sc);
  __m128d s2 = _mm_loadu_pd(sc + 4);
  s4 = _mm256_fmadd_pd(u0a, y0, s4);
  s2 = _mm_fmadd_pd(u0b, _mm256_castpd256_pd128(y0), s2);
  s4 = _mm256_fmadd_pd(u1a, y1, s4);
  s2 = _mm_fmadd_pd(u1b, _mm256_castpd256_pd128(y1), s2);
  _mm256_storeu_pd(sc, s4);
  _mm_storeu_pd(sc + 4, s2);
}
#endif

// Diagonal block of camera a: S += J' M J with M = [m00 m01; m01 m11] symmetric, upper triangle only (all the
// solvers read). Also gc += J' r, wq += J' p, u_diag += squared column norms of J.
template <int kC>
inline void DiagonalTerms(int C, const double* __restrict J0, const double* __restrict J1, double m00, double m01,
                          double m11, const double* __restrict r, double p0, double p1, double* __restrict S,
                          std::int64_t ld, double* __restrict gc, double* __restrict wq, double* __restrict ud) {
#if defined(__AVX2__) && defined(__FMA__)
  if constexpr (kC == 6) {
    // J' M J = sum_c (M J)' rows times J's entries: U0 = m00 J0 + m01 J1, U1 = m01 J0 + m11 J1 in registers,
    // S(:, c) += U0 J0[c] + U1 J1[c] with J's entries broadcast from memory (no temporary goes through memory).
    const __m256d j0a = _mm256_loadu_pd(J0), j1a = _mm256_loadu_pd(J1);
    const __m128d j0b = _mm_loadu_pd(J0 + 4), j1b = _mm_loadu_pd(J1 + 4);
    const __m256d u0a = _mm256_fmadd_pd(j1a, _mm256_set1_pd(m01), _mm256_mul_pd(j0a, _mm256_set1_pd(m00)));
    const __m256d u1a = _mm256_fmadd_pd(j1a, _mm256_set1_pd(m11), _mm256_mul_pd(j0a, _mm256_set1_pd(m01)));
    const __m128d u0b = _mm_fmadd_pd(j1b, _mm_set1_pd(m01), _mm_mul_pd(j0b, _mm_set1_pd(m00)));
    const __m128d u1b = _mm_fmadd_pd(j1b, _mm_set1_pd(m11), _mm_mul_pd(j0b, _mm_set1_pd(m01)));
    for (int c = 0; c < 4; ++c) {  // rows 0..3 hold the upper triangle of columns 0..3
      double* sc = S + c * ld;
      __m256d s4 = _mm256_loadu_pd(sc);
      s4 = _mm256_fmadd_pd(u0a, _mm256_broadcast_sd(J0 + c), s4);
      s4 = _mm256_fmadd_pd(u1a, _mm256_broadcast_sd(J1 + c), s4);
      _mm256_storeu_pd(sc, s4);
    }
    for (int c = 4; c < 6; ++c) RankTwoColumn6(S + c * ld, u0a, u0b, u1a, u1b, J0[c], J1[c]);
    // gc += J' r, wq += J' p, ud += J0^2 + J1^2 (elementwise)
    const __m256d r0 = _mm256_set1_pd(r[0]), r1 = _mm256_set1_pd(r[1]);
    const __m256d q0 = _mm256_set1_pd(p0), q1 = _mm256_set1_pd(p1);
    _mm256_storeu_pd(gc, _mm256_fmadd_pd(j1a, r1, _mm256_fmadd_pd(j0a, r0, _mm256_loadu_pd(gc))));
    _mm_storeu_pd(gc + 4, _mm_fmadd_pd(j1b, _mm256_castpd256_pd128(r1),
                                       _mm_fmadd_pd(j0b, _mm256_castpd256_pd128(r0), _mm_loadu_pd(gc + 4))));
    _mm256_storeu_pd(wq, _mm256_fmadd_pd(j1a, q1, _mm256_fmadd_pd(j0a, q0, _mm256_loadu_pd(wq))));
    _mm_storeu_pd(wq + 4, _mm_fmadd_pd(j1b, _mm256_castpd256_pd128(q1),
                                       _mm_fmadd_pd(j0b, _mm256_castpd256_pd128(q0), _mm_loadu_pd(wq + 4))));
    _mm256_storeu_pd(ud, _mm256_fmadd_pd(j1a, j1a, _mm256_fmadd_pd(j0a, j0a, _mm256_loadu_pd(ud))));
    _mm_storeu_pd(ud + 4, _mm_fmadd_pd(j1b, j1b, _mm_fmadd_pd(j0b, j0b, _mm_loadu_pd(ud + 4))));
    return;
  }
#endif
  constexpr int kN = kC > 0 ? kC : kMaxDynamicCameraDim;
  double T0[kN], T1[kN];
  TwoCombinations<kC>(C, J0, J1, m00, m01, m01, m11, T0, T1);
  RankTwoUpdateUpper<kC>(C, J0, J1, T0, T1, S, ld);
#if defined(ATTSLAM_BA_VECTOR_COLUMNS)
  if constexpr (kC == 6 || kC == 9) {
    Col<kC> j0, j1, acc;
    j0.Load(J0);
    j1.Load(J1);
    acc.Load(gc);
    acc.Add(j0, r[0], j1, r[1]);
    acc.Store(gc);
    acc.Load(wq);
    acc.Add(j0, p0, j1, p1);
    acc.Store(wq);
    for (int c = 0; c < kC; ++c) ud[c] += J0[c] * J0[c] + J1[c] * J1[c];
    return;
  }
#endif
  for (int c = 0; c < C; ++c) {
    gc[c] += J0[c] * r[0] + J1[c] * r[1];
    wq[c] += J0[c] * p0 + J1[c] * p1;
    ud[c] += J0[c] * J0[c] + J1[c] * J1[c];
  }
}

// Off-diagonal block (a, b), a before b: S -= Ja' M Jb with M = [m00 m01; m10 m11]. When both observations are in
// the same camera the block is that camera's diagonal one and receives X + X', X = Ja' M Jb.
template <int kC>
inline void PairTerms(int C, const double* __restrict Ja0, const double* __restrict Ja1, const double* __restrict Jb0,
                      const double* __restrict Jb1, double m00, double m01, double m10, double m11,
                      double* __restrict S, std::int64_t ld, bool same_camera) {
  constexpr int kN = kC > 0 ? kC : kMaxDynamicCameraDim;
  double T0[kN], T1[kN];  // -M Jb
  TwoCombinations<kC>(C, Jb0, Jb1, -m00, -m01, -m10, -m11, T0, T1);
  if (!same_camera) {
    RankTwoUpdate<kC>(C, Ja0, Ja1, T0, T1, S, ld);
    return;
  }
  RankTwoUpdateUpper<kC>(C, Ja0, Ja1, T0, T1, S, ld);  // X + X' on the upper triangle
  RankTwoUpdateUpper<kC>(C, T0, T1, Ja0, Ja1, S, ld);
}

#if defined(__AVX2__) && defined(__FMA__)
#include "kernels/ba/internal/schur_kernel_point6_avx2.h"
#endif

template <int kC>
int EliminatePoints(const SchurInput& in, int begin, int end, const SchurOutput& out) {
  const int C = kC > 0 ? kC : in.cam_dim;
  const std::int64_t ld = in.ld;
  auto diag_offset = [&](int blk) {
    return in.dense ? static_cast<std::int64_t>(blk) * C * ld + static_cast<std::int64_t>(blk) * C
                    : in.diag_offset[blk];
  };
  int bad = -1;
  for (int j = begin; j < end; ++j) {
    const char role = in.point_role[j];
    if (role == kPointSkip) continue;
    const int ob = in.point_begin[j], oe = in.point_begin[j + 1];
    if (role == kPointFixed) {
      for (int k = ob; k < oe; ++k) {
        const int blk = in.obs_block[k];
        if (blk < 0) continue;
        const double* J0 = in.jc + static_cast<std::int64_t>(2 * C) * k;
        DiagonalTerms<kC>(C, J0, J0 + C, 1.0, 0.0, 1.0, in.r + 2 * k, 0.0, 0.0, out.values + diag_offset(blk), ld,
                          out.gc + blk * C, out.wq + blk * C, out.u_diag + blk * C);
      }
      continue;
    }
    // V + D and its inverse.
    double V[9];
    for (int i = 0; i < 9; ++i) V[i] = in.v[9 * j + i];
    double* d = out.dpd + 3 * j;
    for (int i = 0; i < 3; ++i) {
      d[i] = Clamp(V[4 * i], in.min_diagonal, in.max_diagonal) * in.inv_radius;
      V[4 * i] += d[i];
    }
    double* Vi = out.vinv + 9 * j;
    if (!InverseSpd3(V, Vi)) {
      bad = j;
      for (int i = 0; i < 9; ++i) Vi[i] = 0.0;
      continue;
    }
    const double* g = in.gp + 3 * j;
    const double q[3] = {Vi[0] * g[0] + Vi[1] * g[1] + Vi[2] * g[2], Vi[3] * g[0] + Vi[4] * g[1] + Vi[5] * g[2],
                         Vi[6] * g[0] + Vi[7] * g[1] + Vi[8] * g[2]};
    std::int64_t pair = in.dense ? 0 : in.pair_begin[j];
#if defined(__AVX2__) && defined(__FMA__)
    if constexpr (kC == 6) {
      if (in.dense) {
        FreeTermsOfPoint6<true>(in, out, ob, oe, Vi, q, pair);
      } else {
        FreeTermsOfPoint6<false>(in, out, ob, oe, Vi, q, pair);
      }
      continue;
    }
#endif
    int m = 0;
    for (int k = ob; k < oe; ++k) {
      const int blk = in.obs_block[k];
      if (blk < 0) continue;
      const double* P = in.jp + 6 * k;  // rows P0 = P[0..2], P1 = P[3..5]
      double* G = out.scratch + 6 * m;  // G = P V^-1, rows G0 = G[0..2], G1 = G[3..5]
      for (int c = 0; c < 3; ++c) {
        G[c] = P[0] * Vi[c] + P[1] * Vi[3 + c] + P[2] * Vi[6 + c];
        G[3 + c] = P[3] * Vi[c] + P[4] * Vi[3 + c] + P[5] * Vi[6 + c];
      }
      const double m00 = 1.0 - (G[0] * P[0] + G[1] * P[1] + G[2] * P[2]);
      const double m01 = -(G[0] * P[3] + G[1] * P[4] + G[2] * P[5]);
      const double m11 = 1.0 - (G[3] * P[3] + G[4] * P[4] + G[5] * P[5]);
      const double p0 = P[0] * q[0] + P[1] * q[1] + P[2] * q[2];
      const double p1 = P[3] * q[0] + P[4] * q[1] + P[5] * q[2];
      const double* J0 = in.jc + static_cast<std::int64_t>(2 * C) * k;
      DiagonalTerms<kC>(C, J0, J0 + C, m00, m01, m11, in.r + 2 * k, p0, p1, out.values + diag_offset(blk), ld,
                        out.gc + blk * C, out.wq + blk * C, out.u_diag + blk * C);
      out.scratch_index[2 * m] = k;
      out.scratch_index[2 * m + 1] = blk;
      ++m;
    }
    for (int a = 0; a < m; ++a) {
      const int ka = out.scratch_index[2 * a], ba = out.scratch_index[2 * a + 1];
      const double* Ga = out.scratch + 6 * a;
      const double* Ja0 = in.jc + static_cast<std::int64_t>(2 * C) * ka;
      for (int b = a + 1; b < m; ++b) {
        const int kb = out.scratch_index[2 * b], bb = out.scratch_index[2 * b + 1];
        const double* Pb = in.jp + 6 * kb;
        const double m00 = Ga[0] * Pb[0] + Ga[1] * Pb[1] + Ga[2] * Pb[2];
        const double m01 = Ga[0] * Pb[3] + Ga[1] * Pb[4] + Ga[2] * Pb[5];
        const double m10 = Ga[3] * Pb[0] + Ga[4] * Pb[1] + Ga[5] * Pb[2];
        const double m11 = Ga[3] * Pb[3] + Ga[4] * Pb[4] + Ga[5] * Pb[5];
        const std::int64_t off = in.dense ? static_cast<std::int64_t>(bb) * C * ld + static_cast<std::int64_t>(ba) * C
                                          : in.pair_offset[pair++];
        const double* Jb0 = in.jc + static_cast<std::int64_t>(2 * C) * kb;
        PairTerms<kC>(C, Ja0, Ja0 + C, Jb0, Jb0 + C, m00, m01, m10, m11, out.values + off, ld, ba == bb);
      }
    }
  }
  return bad;
}
