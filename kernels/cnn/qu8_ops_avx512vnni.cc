// AVX-512 VNNI similarity lambda (the other non-conv ops use the AVX2 versions, SelectQOps): the u8 x u8 rewrite of
// qu8_ops_avxvnni.cc on 64 channels per VPDPBUSD, with the channel tail as a zero-masked load (a masked-off lane
// holds q = 0, so each of its products q (x - 128) and its sum term are 0). sum q comes from VPDPBUSD against s8 ones
// and is folded into each int32 lane, q (p - 128) + 128 q = p q, so each lane holds an exact partial dot and one
// horizontal sum per dot remains.
// GCC 12's AVX-512 reduction and extract intrinsics pass an _mm256_undefined_* operand that -Wmaybe-uninitialized
// reports once inlined (a false positive inside the compiler's own header). Clang has no such warning (and warns
// about the unknown group), so the pragma is GCC's only.
#pragma GCC diagnostic push
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include "kernels/cnn/qu8_ops_internal.h"

namespace attslam::kernels::cnn {
namespace {

inline std::int64_t HSum32(__m512i v) {
  return _mm512_reduce_add_epi32(v);
}

inline __mmask64 TailMask(int n) {
  return n >= 64 ? ~__mmask64{0} : (__mmask64{1} << n) - 1;
}

}  // namespace

float qu8_similarity_lambda__avx512vnni(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c, int d) {
  const __m512i flip = _mm512_set1_epi8(static_cast<char>(0x80)), ones = _mm512_set1_epi8(1);
  auto energy = [c, flip, ones](const std::uint8_t* p) {
    __m512i s = _mm512_setzero_si512(), sum = _mm512_setzero_si512();
    for (int ch = 0; ch < c; ch += 64) {
      const __m512i v = _mm512_maskz_loadu_epi8(TailMask(c - ch), p + ch);
      s = _mm512_dpbusd_epi32(s, v, _mm512_xor_si512(v, flip));
      sum = _mm512_dpbusd_epi32(sum, v, ones);
    }
    return HSum32(_mm512_add_epi32(s, _mm512_slli_epi32(sum, 7)));
  };
  auto cross = [c, flip, ones](const std::uint8_t* p, const std::uint8_t* q, std::int64_t* pq, std::int64_t* qq) {
    __m512i s = _mm512_setzero_si512(), e = _mm512_setzero_si512(), sum = _mm512_setzero_si512();
    for (int ch = 0; ch < c; ch += 64) {
      const __mmask64 m = TailMask(c - ch);
      const __m512i u = _mm512_maskz_loadu_epi8(m, p + ch), v = _mm512_maskz_loadu_epi8(m, q + ch);
      s = _mm512_dpbusd_epi32(s, v, _mm512_xor_si512(u, flip));
      e = _mm512_dpbusd_epi32(e, v, _mm512_xor_si512(v, flip));
      sum = _mm512_dpbusd_epi32(sum, v, ones);
    }
    const __m512i sq = _mm512_slli_epi32(sum, 7);
    *pq = HSum32(_mm512_add_epi32(s, sq)), *qq = HSum32(_mm512_add_epi32(e, sq));
  };
  return SimilarityLambda(a, b, h, w, c, d, energy, cross);
}

}  // namespace attslam::kernels::cnn

#pragma GCC diagnostic pop
