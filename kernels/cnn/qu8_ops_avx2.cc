// AVX2 versions of the non-conv int8 ops (qu8_conv.h). Pool and upsample work on 32 / 16 / 8 channel chunks of a
// pixel with scalar tails (pixel strides are arbitrary and bytes past c are never touched). The lambda's dots
// widen u8 to int16 and use VPMADDWD: a0 b0 + a1 b1 <= 2 255^2 fits int32, exact (VPMADDUBSW is u8 x s8 and
// saturates to int16). The EMA runs the scalar expression lane-wise: CVTDQ2PS, MULPS, MULPS, ADDPS, MULPS,
// ROUNDPS in the current (default round-to-nearest-even) direction, then the clamp: bit-identical to scalar.
#include <immintrin.h>

#include "kernels/cnn/qu8_ops_internal.h"

namespace attslam::kernels::cnn {
namespace {

inline __m256i Widen16(const std::uint8_t* p) {
  return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

inline std::int64_t HSum(__m256i v) {
  const __m128i s = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  const __m128i t = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4e));
  return _mm_cvtsi128_si32(_mm_add_epi32(t, _mm_shuffle_epi32(t, 0xb1)));
}

}  // namespace

void u8_maxpool2x2__avx2(const std::uint8_t* in, std::size_t irs, std::size_t ips, int h, int w, int c,
                         std::uint8_t* out, std::size_t ors, std::size_t ops) {
  for (int y = 0; y < h / 2; ++y) {
    for (int x = 0; x < w / 2; ++x) {
      const std::uint8_t* p = in + 2 * y * irs + 2 * x * ips;
      const std::uint8_t *p1 = p + ips, *p2 = p + irs, *p3 = p + irs + ips;
      std::uint8_t* o = out + y * ors + x * ops;
      int ch = 0;
      for (; ch + 32 <= c; ch += 32) {
        auto ld = [ch](const std::uint8_t* q) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + ch)); };
        const __m256i m = _mm256_max_epu8(_mm256_max_epu8(ld(p), ld(p1)), _mm256_max_epu8(ld(p2), ld(p3)));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + ch), m);
      }
      for (; ch + 16 <= c; ch += 16) {
        auto ld = [ch](const std::uint8_t* q) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + ch)); };
        _mm_storeu_si128(reinterpret_cast<__m128i*>(o + ch),
                         _mm_max_epu8(_mm_max_epu8(ld(p), ld(p1)), _mm_max_epu8(ld(p2), ld(p3))));
      }
      for (; ch + 8 <= c; ch += 8) {
        auto ld = [ch](const std::uint8_t* q) { return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(q + ch)); };
        _mm_storel_epi64(reinterpret_cast<__m128i*>(o + ch),
                         _mm_max_epu8(_mm_max_epu8(ld(p), ld(p1)), _mm_max_epu8(ld(p2), ld(p3))));
      }
      for (; ch < c; ++ch) o[ch] = std::max(std::max(p[ch], p1[ch]), std::max(p2[ch], p3[ch]));
    }
  }
}

void u8_upsample2x__avx2(const std::uint8_t* in, std::size_t irs, std::size_t ips, int h, int w, int c,
                         std::uint8_t* out, std::size_t ors, std::size_t ops) {
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = in + y * irs + x * ips;
      std::uint8_t* o[4];
      o[0] = out + 2 * y * ors + 2 * x * ops, o[1] = o[0] + ops, o[2] = o[0] + ors, o[3] = o[2] + ops;
      int ch = 0;
      for (; ch + 32 <= c; ch += 32) {
        const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + ch));
        for (std::uint8_t* q : o) _mm256_storeu_si256(reinterpret_cast<__m256i*>(q + ch), v);
      }
      for (; ch + 16 <= c; ch += 16) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + ch));
        for (std::uint8_t* q : o) _mm_storeu_si128(reinterpret_cast<__m128i*>(q + ch), v);
      }
      for (; ch + 8 <= c; ch += 8) {
        const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + ch));
        for (std::uint8_t* q : o) _mm_storel_epi64(reinterpret_cast<__m128i*>(q + ch), v);
      }
      for (; ch < c; ++ch) {
        for (std::uint8_t* q : o) q[ch] = p[ch];
      }
    }
  }
}

float qu8_similarity_lambda__avx2(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c, int d) {
  auto energy = [c](const std::uint8_t* p) {
    __m256i s = _mm256_setzero_si256();
    int ch = 0;
    for (; ch + 16 <= c; ch += 16) {
      const __m256i v = Widen16(p + ch);
      s = _mm256_add_epi32(s, _mm256_madd_epi16(v, v));
    }
    std::int64_t r = HSum(s);
    for (; ch < c; ++ch) r += static_cast<std::int32_t>(p[ch]) * p[ch];
    return r;
  };
  auto cross = [c](const std::uint8_t* p, const std::uint8_t* q, std::int64_t* pq, std::int64_t* qq) {
    __m256i s = _mm256_setzero_si256(), e = _mm256_setzero_si256();
    int ch = 0;
    for (; ch + 16 <= c; ch += 16) {
      const __m256i u = Widen16(p + ch), v = Widen16(q + ch);
      s = _mm256_add_epi32(s, _mm256_madd_epi16(u, v));
      e = _mm256_add_epi32(e, _mm256_madd_epi16(v, v));
    }
    std::int64_t rs = HSum(s), re = HSum(e);
    for (; ch < c; ++ch) rs += static_cast<std::int32_t>(p[ch]) * q[ch], re += static_cast<std::int32_t>(q[ch]) * q[ch];
    *pq = rs, *qq = re;
  };
  return SimilarityLambda(a, b, h, w, c, d, energy, cross);
}

void qs32_ema_relu_qu8__avx2(const std::int32_t* acc, const float* acc_scale, int h, int w, int c, float beta,
                             float inv_out_scale, float* state, std::uint8_t* out, std::size_t ors, std::size_t ops) {
  const float omb = 1.0f - beta;
  const __m256 vb = _mm256_set1_ps(beta), vomb = _mm256_set1_ps(omb), vinv = _mm256_set1_ps(inv_out_scale);
  const __m256 lo = _mm256_setzero_ps(), hi = _mm256_set1_ps(255.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * w + x) * c;
      std::uint8_t* o = out + y * ors + x * ops;
      int ch = 0;
      for (; ch + 8 <= c; ch += 8) {
        const __m256 xv =
            _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(acc + i + ch))),
                          _mm256_loadu_ps(acc_scale + ch));
        const __m256 s = _mm256_add_ps(_mm256_mul_ps(vb, xv), _mm256_mul_ps(vomb, _mm256_loadu_ps(state + i + ch)));
        _mm256_storeu_ps(state + i + ch, s);
        // clamp(nearbyint(v), 0, 255): MAXPS / MINPS return the second operand on ties and NaN-free inputs
        // give the same value as std::clamp; -0 becomes +0, which converts to the same byte.
        const __m256 r = _mm256_min_ps(
            _mm256_max_ps(_mm256_round_ps(_mm256_mul_ps(s, vinv), _MM_FROUND_CUR_DIRECTION | _MM_FROUND_NO_EXC), lo),
            hi);
        const __m256i q = _mm256_cvtps_epi32(r);
        const __m128i q16 = _mm_packus_epi32(_mm256_castsi256_si128(q), _mm256_extracti128_si256(q, 1));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(o + ch), _mm_packus_epi16(q16, q16));
      }
      for (; ch < c; ++ch) o[ch] = EmaReluOne(acc[i + ch], acc_scale[ch], beta, omb, inv_out_scale, &state[i + ch]);
    }
  }
}

}  // namespace attslam::kernels::cnn
