// The AVX2 free-camera terms of one eliminated point for C = 6 (math and layouts: schur_kernel.h). A fragment of
// schur_kernel_impl.h, included by it (inside the ISA's namespace, AVX2 + FMA builds only) after the helpers it
// uses: no include guard and no includes, like that file.

// The free-camera terms of one eliminated point for C = 6 (AVX2), the local-BA case. Per observation a, packed
// into the scratch record of kSchurScratchPerObservation doubles [P_a0 0 | P_a1 0 | J_a (12) | G_a0 0 | G_a1 0 |
// key, 3 unused], key = the block column's offset blk 6 ld (dense) or blk (sparse), an int64 in a double's bytes:
// G_a = P_a V^-1 from V^-1's rows in registers, the 2 x 2 core M = I - G_a P_a' and P_a q as four 3-term dot
// products summed across lanes together, then the diagonal terms as DiagonalTerms' AVX2 path. The pairs:
// S_ab -= J_a' (G_a P_b') J_b is evaluated as U J_b with U = -(J_a' G_a) P_b' (6 x 2): per a the three columns
// Y_k = -(J_a' G_a)(:, k) stay in registers (4 + 2 lanes each); per pair U = sum_k Y_k [P_b0k P_b1k] takes P_b's
// entries and then S(:, c) += U_0 J_b0[c] + U_1 J_b1[c] takes J_b's, all as broadcast loads from b's record: no
// per-pair scalar arithmetic, one add for the block's offset (key_b + 6 ba), and no temporary through memory.
template <bool kDense>
inline void FreeTermsOfPoint6(const SchurInput& in, const SchurOutput& out, int ob, int oe, const double* Vi,
                              const double* q, std::int64_t pair) {
  constexpr int kRec = kSchurScratchPerObservation;
  const std::int64_t ld = in.ld;
  const __m256d zero = _mm256_setzero_pd();
  const __m256d vr0 = _mm256_setr_pd(Vi[0], Vi[1], Vi[2], 0.0), vr1 = _mm256_setr_pd(Vi[3], Vi[4], Vi[5], 0.0),
                vr2 = _mm256_setr_pd(Vi[6], Vi[7], Vi[8], 0.0);
  const __m256d qv = _mm256_setr_pd(q[0], q[1], q[2], 0.0);
  const __m256d one_zero = _mm256_setr_pd(1.0, 0.0, 1.0, 0.0);
  int m = 0;
  for (int k = ob; k < oe; ++k) {
    const int blk = in.obs_block[k];
    if (blk < 0) continue;
    double* rec = out.scratch + kRec * m;
    const std::int64_t key = kDense ? static_cast<std::int64_t>(blk) * 6 * ld : blk;
    __builtin_memcpy(rec + 28, &key, sizeof(key));
    out.scratch_index[2 * m] = blk;
    ++m;
    const double* P = in.jp + 6 * static_cast<std::int64_t>(k);
    const double* J = in.jc + 12 * static_cast<std::int64_t>(k);
    const __m256d p0 = _mm256_blend_pd(_mm256_loadu_pd(P), zero, 8);
    const __m256d p1 = _mm256_blend_pd(_mm256_permute4x64_pd(_mm256_loadu_pd(P + 2), 0xF9), zero, 8);  // P[3..5]
    const __m256d g0 =
        _mm256_fmadd_pd(vr2, _mm256_broadcast_sd(P + 2),
                        _mm256_fmadd_pd(vr1, _mm256_broadcast_sd(P + 1), _mm256_mul_pd(vr0, _mm256_broadcast_sd(P))));
    const __m256d g1 = _mm256_fmadd_pd(
        vr2, _mm256_broadcast_sd(P + 5),
        _mm256_fmadd_pd(vr1, _mm256_broadcast_sd(P + 4), _mm256_mul_pd(vr0, _mm256_broadcast_sd(P + 3))));
    const __m256d j0a = _mm256_loadu_pd(J), j1a = _mm256_loadu_pd(J + 6);
    const __m256d jmid = _mm256_loadu_pd(J + 4);  // J0[4..5], J1[0..1]
    const __m128d j0b = _mm256_castpd256_pd128(jmid), j1b = _mm_loadu_pd(J + 10);
    _mm256_storeu_pd(rec, p0);
    _mm256_storeu_pd(rec + 4, p1);
    _mm256_storeu_pd(rec + 8, j0a);
    _mm256_storeu_pd(rec + 12, jmid);
    _mm256_storeu_pd(rec + 16, _mm256_loadu_pd(J + 8));
    _mm256_storeu_pd(rec + 20, g0);
    _mm256_storeu_pd(rec + 24, g1);
    // L = (G0.P0, G0.P1, G1.P1, q.P0): hadd pairs lanes (0, 1) and (2, 3) of two products at once.
    const __m256d t0 = _mm256_hadd_pd(_mm256_mul_pd(g0, p0), _mm256_mul_pd(g0, p1));
    const __m256d t1 = _mm256_hadd_pd(_mm256_mul_pd(g1, p1), _mm256_mul_pd(qv, p0));
    const __m256d L = _mm256_add_pd(_mm256_permute2f128_pd(t0, t1, 0x20), _mm256_permute2f128_pd(t0, t1, 0x31));
    const __m256d M = _mm256_sub_pd(one_zero, L);  // (m00, m01, m11, -p0)
    const __m256d m00 = _mm256_permute4x64_pd(M, 0x00), m01 = _mm256_permute4x64_pd(M, 0x55),
                  m11 = _mm256_permute4x64_pd(M, 0xAA), q0 = _mm256_permute4x64_pd(L, 0xFF);
    const __m256d q1 = _mm256_set1_pd(P[3] * q[0] + P[4] * q[1] + P[5] * q[2]);
    // Diagonal block: U0 = m00 J0 + m01 J1, U1 = m01 J0 + m11 J1; S(:, c) += U0 J0[c] + U1 J1[c] (upper).
    double* S = out.values + (in.dense ? static_cast<std::int64_t>(blk) * 6 * ld + static_cast<std::int64_t>(blk) * 6
                                       : in.diag_offset[blk]);
    const __m256d u0a = _mm256_fmadd_pd(j1a, m01, _mm256_mul_pd(j0a, m00));
    const __m256d u1a = _mm256_fmadd_pd(j1a, m11, _mm256_mul_pd(j0a, m01));
    const __m128d u0b = _mm_fmadd_pd(j1b, _mm256_castpd256_pd128(m01), _mm_mul_pd(j0b, _mm256_castpd256_pd128(m00)));
    const __m128d u1b = _mm_fmadd_pd(j1b, _mm256_castpd256_pd128(m11), _mm_mul_pd(j0b, _mm256_castpd256_pd128(m01)));
    double* sc = S;
    for (int c = 0; c < 4; ++c, sc += ld) {
      __m256d s4 = _mm256_loadu_pd(sc);
      s4 = _mm256_fmadd_pd(u0a, _mm256_broadcast_sd(J + c), s4);
      s4 = _mm256_fmadd_pd(u1a, _mm256_broadcast_sd(J + 6 + c), s4);
      _mm256_storeu_pd(sc, s4);
    }
    for (int c = 4; c < 6; ++c, sc += ld) RankTwoColumn6(sc, u0a, u0b, u1a, u1b, J[c], J[6 + c]);
    // gc += J' r, wq += J' (P q), ud += J0^2 + J1^2 (elementwise)
    const double* r = in.r + 2 * static_cast<std::int64_t>(k);
    const __m256d r0 = _mm256_broadcast_sd(r), r1 = _mm256_broadcast_sd(r + 1);
    double* gc = out.gc + blk * 6;
    double* wq = out.wq + blk * 6;
    double* ud = out.u_diag + blk * 6;
    _mm256_storeu_pd(gc, _mm256_fmadd_pd(j1a, r1, _mm256_fmadd_pd(j0a, r0, _mm256_loadu_pd(gc))));
    _mm_storeu_pd(gc + 4, _mm_fmadd_pd(j1b, _mm256_castpd256_pd128(r1),
                                       _mm_fmadd_pd(j0b, _mm256_castpd256_pd128(r0), _mm_loadu_pd(gc + 4))));
    _mm256_storeu_pd(wq, _mm256_fmadd_pd(j1a, q1, _mm256_fmadd_pd(j0a, q0, _mm256_loadu_pd(wq))));
    _mm_storeu_pd(wq + 4, _mm_fmadd_pd(j1b, _mm256_castpd256_pd128(q1),
                                       _mm_fmadd_pd(j0b, _mm256_castpd256_pd128(q0), _mm_loadu_pd(wq + 4))));
    _mm256_storeu_pd(ud, _mm256_fmadd_pd(j1a, j1a, _mm256_fmadd_pd(j0a, j0a, _mm256_loadu_pd(ud))));
    _mm_storeu_pd(ud + 4, _mm_fmadd_pd(j1b, j1b, _mm_fmadd_pd(j0b, j0b, _mm_loadu_pd(ud + 4))));
  }
  double* values = out.values;
  const std::int64_t* pair_offset = in.pair_offset;
  for (int a = 0; a + 1 < m; ++a) {
    const double* ra = out.scratch + kRec * a;
    const int ba = out.scratch_index[2 * a];
    std::int64_t key_a;
    __builtin_memcpy(&key_a, ra + 28, sizeof(key_a));
    const __m256d ja0 = _mm256_loadu_pd(ra + 8), ja1 = _mm256_loadu_pd(ra + 14);
    const __m128d jb0 = _mm_loadu_pd(ra + 12), jb1 = _mm_loadu_pd(ra + 18);
    __m256d ya[3];
    __m128d yb[3];
    for (int k = 0; k < 3; ++k) {  // Y_k = -(J_a0 G_a0[k] + J_a1 G_a1[k])
      const __m256d g0 = _mm256_broadcast_sd(ra + 20 + k), g1 = _mm256_broadcast_sd(ra + 24 + k);
      ya[k] = _mm256_fnmsub_pd(ja0, g0, _mm256_mul_pd(ja1, g1));
      yb[k] = _mm_fnmsub_pd(jb0, _mm256_castpd256_pd128(g0), _mm_mul_pd(jb1, _mm256_castpd256_pd128(g1)));
    }
    const std::int64_t row = static_cast<std::int64_t>(ba) * 6;
    const double* rb = ra + kRec;
    for (int b = a + 1; b < m; ++b, rb += kRec) {
      std::int64_t key_b;
      __builtin_memcpy(&key_b, rb + 28, sizeof(key_b));
      const std::int64_t off = kDense ? key_b + row : pair_offset[pair];
      ++pair;
      const double* Jb = rb + 8;
      __m256d u0a, u1a;
      __m128d u0b, u1b;
      {
        const __m256d p0 = _mm256_broadcast_sd(rb), p1 = _mm256_broadcast_sd(rb + 1), p2 = _mm256_broadcast_sd(rb + 2);
        u0a = _mm256_fmadd_pd(ya[2], p2, _mm256_fmadd_pd(ya[1], p1, _mm256_mul_pd(ya[0], p0)));
        u0b = _mm_fmadd_pd(
            yb[2], _mm256_castpd256_pd128(p2),
            _mm_fmadd_pd(yb[1], _mm256_castpd256_pd128(p1), _mm_mul_pd(yb[0], _mm256_castpd256_pd128(p0))));
      }
      {
        const __m256d p0 = _mm256_broadcast_sd(rb + 4), p1 = _mm256_broadcast_sd(rb + 5),
                      p2 = _mm256_broadcast_sd(rb + 6);
        u1a = _mm256_fmadd_pd(ya[2], p2, _mm256_fmadd_pd(ya[1], p1, _mm256_mul_pd(ya[0], p0)));
        u1b = _mm_fmadd_pd(
            yb[2], _mm256_castpd256_pd128(p2),
            _mm_fmadd_pd(yb[1], _mm256_castpd256_pd128(p1), _mm_mul_pd(yb[0], _mm256_castpd256_pd128(p0))));
      }
      double* sc = values + off;
      if (key_a == key_b) {  // two observations in one camera: X + X' on the diagonal block's upper triangle
        double U0[6], U1[6];
        _mm256_storeu_pd(U0, u0a);
        _mm_storeu_pd(U0 + 4, u0b);
        _mm256_storeu_pd(U1, u1a);
        _mm_storeu_pd(U1 + 4, u1b);
        // X = U J_b (U = J_a' N): X(:, c) = U0 Jb0[c] + U1 Jb1[c];  X' (:, c) = Jb0 U0[c] + Jb1 U1[c]
        RankTwoUpdateUpper<6>(6, U0, U1, Jb, Jb + 6, sc, ld);
        RankTwoUpdateUpper<6>(6, Jb, Jb + 6, U0, U1, sc, ld);
        continue;
      }
      for (int c = 0; c < 6; ++c, sc += ld) RankTwoColumn6(sc, u0a, u0b, u1a, u1b, Jb[c], Jb[6 + c]);
    }
  }
}
