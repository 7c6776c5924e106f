// NEON: VCNT counts bits per byte; the two 16-byte halves add to at most 16 per byte, and VADDLV widens the sum
// to 16 bits (a plain u8 reduction would overflow at 256).
#include <arm_neon.h>

#include "kernels/orb/hamming.h"

namespace attslam::kernels::orb {
namespace {

inline std::uint32_t Distance(uint8x16_t q0, uint8x16_t q1, const std::uint8_t* d) {
  const uint8x16_t c0 = vcntq_u8(veorq_u8(q0, vld1q_u8(d)));
  const uint8x16_t c1 = vcntq_u8(veorq_u8(q1, vld1q_u8(d + 16)));
  return vaddlvq_u8(vaddq_u8(c0, c1));
}

}  // namespace

std::uint32_t u8_hamming256__neon(const std::uint8_t* a, const std::uint8_t* b) {
  return Distance(vld1q_u8(a), vld1q_u8(a + 16), b);
}

void u8_hamming256_many__neon(const std::uint8_t* query, const std::uint8_t* db, std::size_t count,
                              std::size_t stride, std::uint32_t* out) {
  const uint8x16_t q0 = vld1q_u8(query);
  const uint8x16_t q1 = vld1q_u8(query + 16);
  for (std::size_t i = 0; i < count; ++i) out[i] = Distance(q0, q1, db + i * stride);
}

}  // namespace attslam::kernels::orb
