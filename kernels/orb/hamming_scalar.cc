// Scalar reference: XOR four 64-bit words and count bits.
#include <bit>
#include <cstring>

#include "kernels/orb/hamming.h"

namespace attslam::kernels::orb {

std::uint32_t u8_hamming256__scalar(const std::uint8_t* a, const std::uint8_t* b) {
  std::uint32_t bits = 0;
  for (std::size_t w = 0; w < kDescriptorBytes / 8; ++w) {
    std::uint64_t wa = 0, wb = 0;
    std::memcpy(&wa, a + 8 * w, 8);
    std::memcpy(&wb, b + 8 * w, 8);
    bits += static_cast<std::uint32_t>(std::popcount(wa ^ wb));
  }
  return bits;
}

void u8_hamming256_many__scalar(const std::uint8_t* query, const std::uint8_t* db, std::size_t count,
                                std::size_t stride, std::uint32_t* out) {
  for (std::size_t i = 0; i < count; ++i) out[i] = u8_hamming256__scalar(query, db + i * stride);
}

HammingKernels SelectHammingKernels(Isa isa) {
  ATTSLAM_CHECK(IsaSupported(isa));
  switch (isa) {
    case Isa::kScalar: return {Isa::kScalar, &u8_hamming256__scalar, &u8_hamming256_many__scalar};
#if defined(__x86_64__)
    case Isa::kAvx2: return {Isa::kAvx2, &u8_hamming256__avx2, &u8_hamming256_many__avx2};
#endif
#if defined(__aarch64__)
    case Isa::kNeon: return {Isa::kNeon, &u8_hamming256__neon, &u8_hamming256_many__neon};
#endif
    default: break;
  }
  ATTSLAM_CHECK(false && "ISA supported by the CPU but not compiled into this build");
  return {};
}

}  // namespace attslam::kernels::orb
