// The pinhole linearisation kernel (math and layouts: linearize_kernel.h). Like schur_kernel_impl.h: no include
// guard and no includes, included once inside each ISA's namespace after linearize_kernel.h and schur_kernel.h (and
// <immintrin.h> in the AVX2 build, which has an intrinsic back-substitution), and no std:: or Eigen function is
// called, so no inline function is shared between builds for different ISAs.

inline double LinearizePinholePoints(const PinholeLinearizeInput& in, int begin, int end) {
  const double delta = in.huber_delta;
  const double delta2 = delta * delta;
  double cost = 0.0;
  for (int j = begin; j < end; ++j) {
    const char role = in.point_role[j];
    if (role == kPointSkip) continue;
    const bool pfree = role == kPointEliminate;
    const double X0 = in.points[3 * j], X1 = in.points[3 * j + 1], X2 = in.points[3 * j + 2];
    double v00 = 0, v01 = 0, v02 = 0, v11 = 0, v12 = 0, v22 = 0, g0 = 0, g1 = 0, g2 = 0;
    for (int k = in.point_begin[j]; k < in.point_begin[j + 1]; ++k) {
      const ObservationRecord& rec = in.obs[k];
      const double* cam = in.cameras + kPackedPinholeCamera * rec.camera;
      const double* R = cam;
      const double px = R[0] * X0 + R[1] * X1 + R[2] * X2 + cam[9];
      const double py = R[3] * X0 + R[4] * X1 + R[5] * X2 + cam[10];
      const double pz = R[6] * X0 + R[7] * X1 + R[8] * X2 + cam[11];
      const double fx = cam[12], fy = cam[13];
      const double iz = 1.0 / pz;
      const double xz = px * iz, yz = py * iz;
      const double e0 = fx * xz + cam[14] - rec.u, e1 = fy * yz + cam[15] - rec.v;
      const double s = rec.info_weight * (e0 * e0 + e1 * e1);
      // sqrt(rho'(s)) = sqrt(delta / sqrt(s)) in the linear part of the Huber, where rho(s) = 2 delta sqrt(s) -
      // delta^2.
      double robust = 1.0;
      if (delta <= 0.0 || s <= delta2) {
        cost += s;
      } else {
        const double rs = __builtin_sqrt(s);
        robust = __builtin_sqrt(delta / rs);
        cost += 2.0 * delta * rs - delta2;
      }
      const double sw = rec.sqrt_info_weight * robust;
      const double a00 = sw * fx * iz, a02 = -a00 * xz;  // a01 = a10 = 0
      const double a11 = sw * fy * iz, a12 = -a11 * yz;
      if (in.obs_block[k] >= 0) {  // rows [a_i, p x a_i]
        double* jc = in.jc + 12 * static_cast<std::int64_t>(k);
        jc[0] = a00, jc[1] = 0.0, jc[2] = a02;
        jc[3] = py * a02, jc[4] = pz * a00 - px * a02, jc[5] = -py * a00;
        jc[6] = 0.0, jc[7] = a11, jc[8] = a12;
        jc[9] = py * a12 - pz * a11, jc[10] = -px * a12, jc[11] = px * a11;
      }
      const double r0 = sw * e0, r1 = sw * e1;
      in.r[2 * k] = r0;
      in.r[2 * k + 1] = r1;
      if (!pfree) continue;
      // P = A R; V += P' P, g += P' r_w
      double* P = in.jp + 6 * static_cast<std::int64_t>(k);
      const double p0 = a00 * R[0] + a02 * R[6], p1 = a00 * R[1] + a02 * R[7], p2 = a00 * R[2] + a02 * R[8];
      const double p3 = a11 * R[3] + a12 * R[6], p4 = a11 * R[4] + a12 * R[7], p5 = a11 * R[5] + a12 * R[8];
      P[0] = p0, P[1] = p1, P[2] = p2, P[3] = p3, P[4] = p4, P[5] = p5;
      v00 += p0 * p0 + p3 * p3;
      v01 += p0 * p1 + p3 * p4;
      v02 += p0 * p2 + p3 * p5;
      v11 += p1 * p1 + p4 * p4;
      v12 += p1 * p2 + p4 * p5;
      v22 += p2 * p2 + p5 * p5;
      g0 += p0 * r0 + p3 * r1;
      g1 += p1 * r0 + p4 * r1;
      g2 += p2 * r0 + p5 * r1;
    }
    double* V = in.v + 9 * static_cast<std::int64_t>(j);
    V[0] = v00, V[1] = v01, V[2] = v02, V[3] = v01, V[4] = v11, V[5] = v12, V[6] = v02, V[7] = v12, V[8] = v22;
    in.gp[3 * j] = g0, in.gp[3 * j + 1] = g1, in.gp[3 * j + 2] = g2;
  }
  return cost;
}

inline PinholeEvaluateSums EvaluatePinholePoints(const PinholeEvaluateInput& in, int begin, int end) {
  const double delta = in.huber_delta;
  const double delta2 = delta * delta;
  PinholeEvaluateSums sums;
  for (int j = begin; j < end; ++j) {
    const char role = in.point_role[j];
    if (role == kPointSkip) continue;
    const int ob = in.point_begin[j], oe = in.point_begin[j + 1];
    double X0 = in.points[3 * j], X1 = in.points[3 * j + 1], X2 = in.points[3 * j + 2];
    if (role == kPointEliminate) {
      double a0 = in.gp[3 * j], a1 = in.gp[3 * j + 1], a2 = in.gp[3 * j + 2];
#if defined(__AVX2__) && defined(__FMA__)
      // The same sums in registers: J_a dc_a as two 6-term dot products reduced across lanes together, then
      // a += P_a0' e0 + P_a1' e1 on 3 of 4 lanes (lane 3 carries a don't-care).
      __m256d acc = _mm256_maskload_pd(in.gp + 3 * static_cast<std::int64_t>(j), _mm256_setr_epi64x(-1, -1, -1, 0));
      for (int k = ob; k < oe; ++k) {
        const int blk = in.obs_block[k];
        if (blk < 0) continue;
        const double* J = in.jc + 12 * static_cast<std::int64_t>(k);
        const double* d = in.dc + 6 * static_cast<std::int64_t>(blk);
        const __m256d da = _mm256_loadu_pd(d);
        const __m128d db = _mm_loadu_pd(d + 4);
        const __m256d h =
            _mm256_hadd_pd(_mm256_mul_pd(_mm256_loadu_pd(J), da), _mm256_mul_pd(_mm256_loadu_pd(J + 6), da));
        const __m128d e = _mm_add_pd(
            _mm_add_pd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd(h, 1)),
            _mm_hadd_pd(_mm_mul_pd(_mm_loadu_pd(J + 4), db), _mm_mul_pd(_mm_loadu_pd(J + 10), db)));  // (e0, e1)
        const double* P = in.jp + 6 * static_cast<std::int64_t>(k);
        const __m256d p1 = _mm256_permute4x64_pd(_mm256_loadu_pd(P + 2), 0xF9);  // P[3..5]
        const __m256d e4 = _mm256_castpd128_pd256(e);
        acc = _mm256_fmadd_pd(_mm256_loadu_pd(P), _mm256_permute4x64_pd(e4, 0x00), acc);
        acc = _mm256_fmadd_pd(p1, _mm256_permute4x64_pd(e4, 0x55), acc);
      }
      double acc4[4];
      _mm256_storeu_pd(acc4, acc);
      a0 = acc4[0], a1 = acc4[1], a2 = acc4[2];
#else
      for (int k = ob; k < oe; ++k) {
        const int blk = in.obs_block[k];
        if (blk < 0) continue;
        const double* J = in.jc + 12 * static_cast<std::int64_t>(k);
        const double* d = in.dc + 6 * static_cast<std::int64_t>(blk);
        // J_a dc_a, summed as a tree (short dependency chains)
        const double e0 = (J[0] * d[0] + J[1] * d[1]) + (J[2] * d[2] + J[3] * d[3]) + (J[4] * d[4] + J[5] * d[5]);
        const double e1 = (J[6] * d[0] + J[7] * d[1]) + (J[8] * d[2] + J[9] * d[3]) + (J[10] * d[4] + J[11] * d[5]);
        const double* P = in.jp + 6 * static_cast<std::int64_t>(k);
        a0 += P[0] * e0 + P[3] * e1;
        a1 += P[1] * e0 + P[4] * e1;
        a2 += P[2] * e0 + P[5] * e1;
      }
#endif
      const double* Vi = in.vinv + 9 * static_cast<std::int64_t>(j);
      const double d0 = -(Vi[0] * a0 + Vi[1] * a1 + Vi[2] * a2);
      const double d1 = -(Vi[3] * a0 + Vi[4] * a1 + Vi[5] * a2);
      const double d2 = -(Vi[6] * a0 + Vi[7] * a1 + Vi[8] * a2);
      double* dp = in.dp + 3 * static_cast<std::int64_t>(j);
      dp[0] = d0, dp[1] = d1, dp[2] = d2;
      X0 += d0, X1 += d1, X2 += d2;
      double* Xc = in.cand_points + 3 * static_cast<std::int64_t>(j);
      Xc[0] = X0, Xc[1] = X1, Xc[2] = X2;
      const double* g = in.gp + 3 * j;
      const double* D = in.dpd + 3 * j;
      sums.twice_decrease += d0 * (-g[0] + D[0] * d0) + d1 * (-g[1] + D[1] * d1) + d2 * (-g[2] + D[2] * d2);
    }
    if (in.skip_cost) continue;
    for (int k = ob; k < oe; ++k) {
      const ObservationRecord& rec = in.obs[k];
      const double* cam = in.cameras + kPackedPinholeCamera * rec.camera;
      const double* R = cam;
      const double px = R[0] * X0 + R[1] * X1 + R[2] * X2 + cam[9];
      const double py = R[3] * X0 + R[4] * X1 + R[5] * X2 + cam[10];
      const double pz = R[6] * X0 + R[7] * X1 + R[8] * X2 + cam[11];
      const double iz = 1.0 / pz;
      const double e0 = cam[12] * px * iz + cam[14] - rec.u, e1 = cam[13] * py * iz + cam[15] - rec.v;
      const double s = rec.info_weight * (e0 * e0 + e1 * e1);
      sums.cost += delta <= 0.0 || s <= delta2 ? s : 2.0 * delta * __builtin_sqrt(s) - delta2;
    }
  }
  return sums;
}
