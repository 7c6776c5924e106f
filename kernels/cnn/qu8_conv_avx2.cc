// AVX2: tiles of 4 output pixels x 16 output channels (two blocks of 8; one block for the tail). Activations are
// widened to int16 pairs and multiplied with VPMADDWD against int16 weight pairs [co][2], which is exact (see
// qu8_conv.h for why not VPMADDUBSW). Requantisation reuses the scalar formula per output (one int64 multiply per 9 cin
// MACs or more).
#include <immintrin.h>

#include "kernels/cnn/qu8_conv_internal.h"

namespace attslam::kernels::cnn {
namespace {

// NP output pixels x NB blocks of 8 output channels: each widened activation pair is used by NB weight vectors.
template <int NP, int NB>
void Tile(const QConvArgs& a, const PackedConv& w, int y, int x, int b) {
  const std::size_t block = static_cast<std::size_t>(w.k) * w.k * w.cin_pad * 8;  // int16 per block
  const std::int16_t* wp = w.w16.data() + b * block;
  __m256i acc[NB][NP];
  for (int n = 0; n < NB; ++n) {
    const __m256i bias = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(w.bias.data() + (b + n) * 8));
    for (int p = 0; p < NP; ++p) acc[n][p] = bias;
  }
  for (int ky = 0; ky < w.k; ++ky) {
    for (int kx = 0; kx < w.k; ++kx) {
      const std::uint8_t* in = a.in + (y + ky) * a.in_row_stride + (x + kx) * a.in_pixel_stride;
      for (int ci = 0; ci < w.cin_pad; ci += 4, wp += 32) {
        __m256i w01[NB], w23[NB];
        for (int n = 0; n < NB; ++n) {
          w01[n] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(wp + n * block));
          w23[n] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(wp + n * block + 16));
        }
        for (int p = 0; p < NP; ++p) {
          const std::uint32_t u = Load4(in + p * a.in_pixel_stride + ci);
          const __m256i lo = _mm256_set1_epi32(static_cast<int>((u & 0xffu) | ((u & 0xff00u) << 8)));
          const __m256i hi = _mm256_set1_epi32(static_cast<int>(((u >> 16) & 0xffu) | ((u >> 8) & 0xff0000u)));
          for (int n = 0; n < NB; ++n) {
            acc[n][p] = _mm256_add_epi32(acc[n][p], _mm256_madd_epi16(lo, w01[n]));
            acc[n][p] = _mm256_add_epi32(acc[n][p], _mm256_madd_epi16(hi, w23[n]));
          }
        }
      }
    }
  }
  alignas(32) std::int32_t out[NP * 8];
  for (int n = 0; n < NB; ++n) {
    for (int p = 0; p < NP; ++p) _mm256_store_si256(reinterpret_cast<__m256i*>(out + p * 8), acc[n][p]);
    StoreTile(a, w, y, x, NP, (b + n) * 8, out);
  }
}

}  // namespace

void qu8s8_conv_relu__avx2(const QConvArgs& a, const PackedConv& w) {
  ATTSLAM_CHECK(w.variant == QVariant::kAvx2 && w.nr == 8 && (a.out_u8 != nullptr) != (a.out_i32 != nullptr));
  ForEachTile<&Tile<4, 2>, &Tile<1, 2>, &Tile<4, 1>, &Tile<1, 1>>(a, w);
}

}  // namespace attslam::kernels::cnn
