// AVX-VNNI similarity lambda (the other non-conv ops use the AVX2 versions, SelectQOps). VPDPBUSD multiplies u8 by
// s8, so the u8 x u8 dots are rewritten exactly as
//   sum p q = sum q (p - 128) + 128 sum q,   sum q q = sum q (q - 128) + 128 sum q
// with (x - 128) = x XOR 0x80 as s8 and sum q from VPDPBUSD against s8 ones, folded into each int32 lane
// (q (p - 128) + 128 q = p q: every lane holds an exact partial dot, below the whole dot < 2^31 for c <= 32768),
// so one horizontal sum per dot remains.
#include <immintrin.h>

#include "kernels/cnn/qu8_ops_internal.h"

namespace attslam::kernels::cnn {
namespace {

inline std::int64_t HSum32(__m256i v) {
  const __m128i s = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  const __m128i t = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4e));
  return _mm_cvtsi128_si32(_mm_add_epi32(t, _mm_shuffle_epi32(t, 0xb1)));
}

}  // namespace

float qu8_similarity_lambda__avxvnni(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c, int d) {
  const __m256i flip = _mm256_set1_epi8(static_cast<char>(0x80)), ones = _mm256_set1_epi8(1);
  auto energy = [c, flip, ones](const std::uint8_t* p) {
    __m256i s = _mm256_setzero_si256(), sum = _mm256_setzero_si256();
    int ch = 0;
    for (; ch + 32 <= c; ch += 32) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + ch));
      s = _mm256_dpbusd_avx_epi32(s, v, _mm256_xor_si256(v, flip));
      sum = _mm256_dpbusd_avx_epi32(sum, v, ones);
    }
    std::int64_t r = HSum32(_mm256_add_epi32(s, _mm256_slli_epi32(sum, 7)));
    for (; ch < c; ++ch) r += static_cast<std::int32_t>(p[ch]) * p[ch];
    return r;
  };
  auto cross = [c, flip, ones](const std::uint8_t* p, const std::uint8_t* q, std::int64_t* pq, std::int64_t* qq) {
    __m256i s = _mm256_setzero_si256(), e = _mm256_setzero_si256(), sum = _mm256_setzero_si256();
    int ch = 0;
    for (; ch + 32 <= c; ch += 32) {
      const __m256i u = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + ch));
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + ch));
      s = _mm256_dpbusd_avx_epi32(s, v, _mm256_xor_si256(u, flip));
      e = _mm256_dpbusd_avx_epi32(e, v, _mm256_xor_si256(v, flip));
      sum = _mm256_dpbusd_avx_epi32(sum, v, ones);
    }
    const __m256i sq = _mm256_slli_epi32(sum, 7);
    std::int64_t rs = HSum32(_mm256_add_epi32(s, sq)), re = HSum32(_mm256_add_epi32(e, sq));
    for (; ch < c; ++ch) rs += static_cast<std::int32_t>(p[ch]) * q[ch], re += static_cast<std::int32_t>(q[ch]) * q[ch];
    *pq = rs, *qq = re;
  };
  return SimilarityLambda(a, b, h, w, c, d, energy, cross);
}

}  // namespace attslam::kernels::cnn
