// AVX2: one-to-one with four POPCNTs (cheapest for a single pair); one-to-many with the nibble-lookup popcount
// (VPSHUFB on both nibbles, VPSADBW to sum bytes) on two descriptors per iteration.
#include <immintrin.h>

#include <cstring>

#include "kernels/orb/hamming.h"

namespace attslam::kernels::orb {
namespace {

inline __m256i PopcountBytes(__m256i v) {
  const __m256i lut = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4,
                                       0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
  const __m256i low_mask = _mm256_set1_epi8(0x0f);
  const __m256i lo = _mm256_and_si256(v, low_mask);
  const __m256i hi = _mm256_and_si256(_mm256_srli_epi16(v, 4), low_mask);
  return _mm256_add_epi8(_mm256_shuffle_epi8(lut, lo), _mm256_shuffle_epi8(lut, hi));
}

// Sum of the four 64-bit lanes of VPSADBW's output.
inline std::uint32_t HorizontalSum64(__m256i sad) {
  const __m128i s = _mm_add_epi64(_mm256_castsi256_si128(sad), _mm256_extracti128_si256(sad, 1));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si64(s) + _mm_extract_epi64(s, 1));
}

}  // namespace

std::uint32_t u8_hamming256__avx2(const std::uint8_t* a, const std::uint8_t* b) {
  std::uint64_t wa[4], wb[4];
  std::memcpy(wa, a, 32);
  std::memcpy(wb, b, 32);
  return static_cast<std::uint32_t>(_mm_popcnt_u64(wa[0] ^ wb[0]) + _mm_popcnt_u64(wa[1] ^ wb[1]) +
                                    _mm_popcnt_u64(wa[2] ^ wb[2]) + _mm_popcnt_u64(wa[3] ^ wb[3]));
}

void u8_hamming256_many__avx2(const std::uint8_t* query, const std::uint8_t* db, std::size_t count,
                              std::size_t stride, std::uint32_t* out) {
  const __m256i q = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query));
  const __m256i zero = _mm256_setzero_si256();
  std::size_t i = 0;
  for (; i + 2 <= count; i += 2) {
    const __m256i d0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(db + i * stride));
    const __m256i d1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(db + (i + 1) * stride));
    out[i] = HorizontalSum64(_mm256_sad_epu8(PopcountBytes(_mm256_xor_si256(q, d0)), zero));
    out[i + 1] = HorizontalSum64(_mm256_sad_epu8(PopcountBytes(_mm256_xor_si256(q, d1)), zero));
  }
  for (; i < count; ++i) {
    const __m256i d = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(db + i * stride));
    out[i] = HorizontalSum64(_mm256_sad_epu8(PopcountBytes(_mm256_xor_si256(q, d)), zero));
  }
}

}  // namespace attslam::kernels::orb
