// NEON dotprod (Armv8.2 SDOT): tiles of 4 output pixels x 16 output channels (two blocks of 8; one for the
// tail). SDOT is s8 x s8, so the activations enter as (a - 128) = a XOR 0x80 and the packed bias carries
// + 128 sum_ci w[co] (PackConv): exact.
#include <arm_neon.h>

#include "kernels/cnn/qu8_conv_internal.h"

namespace attslam::kernels::cnn {
namespace {

// NP output pixels x NB blocks of 8 output channels (two int32x4 accumulators per block and pixel).
template <int NP, int NB>
void Tile(const QConvArgs& a, const PackedConv& w, int y, int x, int b) {
  const std::size_t block = static_cast<std::size_t>(w.k) * w.k * w.cin_pad * 8;  // weights per block
  const std::int8_t* wp = w.w8.data() + b * block;
  int32x4_t lo[NB][NP], hi[NB][NP];
  for (int n = 0; n < NB; ++n) {
    const int32x4_t bl = vld1q_s32(w.bias.data() + (b + n) * 8), bh = vld1q_s32(w.bias.data() + (b + n) * 8 + 4);
    for (int p = 0; p < NP; ++p) lo[n][p] = bl, hi[n][p] = bh;
  }
  for (int ky = 0; ky < w.k; ++ky) {
    for (int kx = 0; kx < w.k; ++kx) {
      const std::uint8_t* in = a.in + (y + ky) * a.in_row_stride + (x + kx) * a.in_pixel_stride;
      for (int ci = 0; ci < w.cin_pad; ci += 4, wp += 32) {
        int8x16_t w0[NB], w1[NB];
        for (int n = 0; n < NB; ++n) w0[n] = vld1q_s8(wp + n * block), w1[n] = vld1q_s8(wp + n * block + 16);
        for (int p = 0; p < NP; ++p) {
          const std::uint32_t u = Load4(in + p * a.in_pixel_stride + ci) ^ 0x80808080u;
          const int8x16_t av = vreinterpretq_s8_u32(vdupq_n_u32(u));
          for (int n = 0; n < NB; ++n) {
            lo[n][p] = vdotq_s32(lo[n][p], w0[n], av);
            hi[n][p] = vdotq_s32(hi[n][p], w1[n], av);
          }
        }
      }
    }
  }
  std::int32_t out[NP * 8];
  for (int n = 0; n < NB; ++n) {
    for (int p = 0; p < NP; ++p) vst1q_s32(out + p * 8, lo[n][p]), vst1q_s32(out + p * 8 + 4, hi[n][p]);
    StoreTile(a, w, y, x, NP, (b + n) * 8, out);
  }
}

}  // namespace

void qu8s8_conv_relu__neondot(const QConvArgs& a, const PackedConv& w) {
  ATTSLAM_CHECK(w.variant == QVariant::kNeonDot && w.nr == 8 && (a.out_u8 != nullptr) != (a.out_i32 != nullptr));
  ForEachTile<&Tile<4, 2>, &Tile<1, 2>, &Tile<4, 1>, &Tile<1, 1>>(a, w);
}

}  // namespace attslam::kernels::cnn
