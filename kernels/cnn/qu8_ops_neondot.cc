// NEON dotprod similarity lambda (the other non-conv ops use the NEON versions, SelectQOps): UDOT adds four u8 x u8
// products into each u32 lane, exact (dots stay below 2^31 for c <= 32768).
#include <arm_neon.h>

#include "kernels/cnn/qu8_ops_internal.h"

namespace attslam::kernels::cnn {

float qu8_similarity_lambda__neondot(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c, int d) {
  auto energy = [c](const std::uint8_t* p) {
    uint32x4_t s = vdupq_n_u32(0);
    int ch = 0;
    for (; ch + 16 <= c; ch += 16) {
      const uint8x16_t v = vld1q_u8(p + ch);
      s = vdotq_u32(s, v, v);
    }
    std::int64_t r = vaddvq_u32(s);
    for (; ch < c; ++ch) r += static_cast<std::int32_t>(p[ch]) * p[ch];
    return r;
  };
  auto cross = [c](const std::uint8_t* p, const std::uint8_t* q, std::int64_t* pq, std::int64_t* qq) {
    uint32x4_t s = vdupq_n_u32(0), e = vdupq_n_u32(0);
    int ch = 0;
    for (; ch + 16 <= c; ch += 16) {
      const uint8x16_t u = vld1q_u8(p + ch), v = vld1q_u8(q + ch);
      s = vdotq_u32(s, u, v);
      e = vdotq_u32(e, v, v);
    }
    std::int64_t rs = vaddvq_u32(s), re = vaddvq_u32(e);
    for (; ch < c; ++ch) rs += static_cast<std::int32_t>(p[ch]) * q[ch], re += static_cast<std::int32_t>(q[ch]) * q[ch];
    *pq = rs, *qq = re;
  };
  return SimilarityLambda(a, b, h, w, c, d, energy, cross);
}

}  // namespace attslam::kernels::cnn
