// AVX-512 VNNI: tiles of 4 output pixels x 32 output channels (two zmm blocks of 16; one block for the tail).
// VPDPBUSD adds four u8 x s8 products per int32 lane with no intermediate saturation, so the sums equal the scalar
// reference exactly.
#include <immintrin.h>

#include "kernels/cnn/qu8_conv_internal.h"

namespace attslam::kernels::cnn {
namespace {

// NP output pixels x NB blocks of 16 output channels: each broadcast activation quad feeds NB weight vectors.
template <int NP, int NB>
void Tile(const QConvArgs& a, const PackedConv& w, int y, int x, int b) {
  const std::size_t block = static_cast<std::size_t>(w.k) * w.k * w.cin_pad * 16;  // bytes per block
  const std::int8_t* wp = w.w8.data() + b * block;
  __m512i acc[NB][NP];
  for (int n = 0; n < NB; ++n) {
    const __m512i bias = _mm512_loadu_si512(reinterpret_cast<const __m512i*>(w.bias.data() + (b + n) * 16));
    for (int p = 0; p < NP; ++p) acc[n][p] = bias;
  }
  for (int ky = 0; ky < w.k; ++ky) {
    for (int kx = 0; kx < w.k; ++kx) {
      const std::uint8_t* in = a.in + (y + ky) * a.in_row_stride + (x + kx) * a.in_pixel_stride;
      for (int ci = 0; ci < w.cin_pad; ci += 4, wp += 64) {
        __m512i wq[NB];
        for (int n = 0; n < NB; ++n) wq[n] = _mm512_loadu_si512(reinterpret_cast<const __m512i*>(wp + n * block));
        for (int p = 0; p < NP; ++p) {
          const __m512i av = _mm512_set1_epi32(static_cast<int>(Load4(in + p * a.in_pixel_stride + ci)));
          for (int n = 0; n < NB; ++n) acc[n][p] = _mm512_dpbusd_epi32(acc[n][p], av, wq[n]);
        }
      }
    }
  }
  alignas(64) std::int32_t out[NP * 16];
  for (int n = 0; n < NB; ++n) {
    for (int p = 0; p < NP; ++p) _mm512_store_si512(reinterpret_cast<__m512i*>(out + p * 16), acc[n][p]);
    StoreTile(a, w, y, x, NP, (b + n) * 16, out);
  }
}

}  // namespace

void qu8s8_conv_relu__avx512vnni(const QConvArgs& a, const PackedConv& w) {
  ATTSLAM_CHECK(w.variant == QVariant::kAvx512Vnni && w.nr == 16);
  ATTSLAM_CHECK((a.out_u8 != nullptr) != (a.out_i32 != nullptr));
  ForEachTile<&Tile<4, 2>, &Tile<1, 2>, &Tile<4, 1>, &Tile<1, 1>>(a, w);
}

}  // namespace attslam::kernels::cnn
