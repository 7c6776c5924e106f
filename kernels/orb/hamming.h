// Hamming distance between 256-bit ORB descriptors, one-to-one and one-to-many.
//
// Kernel names state their contract (type, operation, ISA): u8_hamming256__avx2 reads two 32-byte descriptors and
// returns the number of differing bits. Every ISA variant returns exactly what the scalar reference returns.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/common/isa.h"

namespace attslam::kernels::orb {

inline constexpr std::size_t kDescriptorBytes = 32;  // 256 binary tests

// Distance between descriptors a and b (32 bytes each, any alignment).
using Hamming256Fn = std::uint32_t (*)(const std::uint8_t* a, const std::uint8_t* b);
// out[i] = distance(query, db + i * stride) for i in [0, count); stride >= 32 bytes.
using Hamming256ManyFn = void (*)(const std::uint8_t* query, const std::uint8_t* db, std::size_t count,
                                  std::size_t stride, std::uint32_t* out);

std::uint32_t u8_hamming256__scalar(const std::uint8_t* a, const std::uint8_t* b);
void u8_hamming256_many__scalar(const std::uint8_t* query, const std::uint8_t* db, std::size_t count,
                                std::size_t stride, std::uint32_t* out);
#if defined(__x86_64__)
std::uint32_t u8_hamming256__avx2(const std::uint8_t* a, const std::uint8_t* b);
void u8_hamming256_many__avx2(const std::uint8_t* query, const std::uint8_t* db, std::size_t count,
                              std::size_t stride, std::uint32_t* out);
#endif
#if defined(__aarch64__)
std::uint32_t u8_hamming256__neon(const std::uint8_t* a, const std::uint8_t* b);
void u8_hamming256_many__neon(const std::uint8_t* query, const std::uint8_t* db, std::size_t count,
                              std::size_t stride, std::uint32_t* out);
#endif

// The dispatch table of one ISA level, resolved once by its owner (a matcher, an extractor).
struct HammingKernels {
  Isa isa = Isa::kScalar;
  Hamming256Fn one = &u8_hamming256__scalar;
  Hamming256ManyFn many = &u8_hamming256_many__scalar;
};

// The kernels for `isa`, which must be supported by this CPU (IsaSupported); aborts otherwise.
HammingKernels SelectHammingKernels(Isa isa);

}  // namespace attslam::kernels::orb
