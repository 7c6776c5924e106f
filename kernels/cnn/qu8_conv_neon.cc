// NEON (baseline aarch64): tiles of 4 output pixels x 16 output channels (two blocks of 8; one for the tail).
// Four activations are widened to int16 and multiplied by int16 weights [ci][8 co] with VMLAL (lane): exact.
#include <arm_neon.h>

#include "kernels/cnn/qu8_conv_internal.h"

namespace attslam::kernels::cnn {
namespace {

// NP output pixels x NB blocks of 8 output channels (two int32x4 accumulators per block and pixel).
template <int NP, int NB>
void Tile(const QConvArgs& a, const PackedConv& w, int y, int x, int b) {
  const std::size_t block = static_cast<std::size_t>(w.k) * w.k * w.cin_pad * 8;  // weights per block
  const std::int16_t* wp = w.w16.data() + b * block;
  int32x4_t lo[NB][NP], hi[NB][NP];
  for (int n = 0; n < NB; ++n) {
    const int32x4_t bl = vld1q_s32(w.bias.data() + (b + n) * 8), bh = vld1q_s32(w.bias.data() + (b + n) * 8 + 4);
    for (int p = 0; p < NP; ++p) lo[n][p] = bl, hi[n][p] = bh;
  }
  for (int ky = 0; ky < w.k; ++ky) {
    for (int kx = 0; kx < w.k; ++kx) {
      const std::uint8_t* in = a.in + (y + ky) * a.in_row_stride + (x + kx) * a.in_pixel_stride;
      for (int ci = 0; ci < w.cin_pad; ci += 4, wp += 32) {
        int16x8_t wv[NB][4];
        for (int n = 0; n < NB; ++n)
          for (int l = 0; l < 4; ++l) wv[n][l] = vld1q_s16(wp + n * block + 8 * l);
        for (int p = 0; p < NP; ++p) {
          const std::uint32_t u = Load4(in + p * a.in_pixel_stride + ci);
          const int16x4_t a4 = vget_low_s16(vreinterpretq_s16_u16(vmovl_u8(vcreate_u8(u))));
          for (int n = 0; n < NB; ++n) {
            lo[n][p] = vmlal_lane_s16(lo[n][p], vget_low_s16(wv[n][0]), a4, 0);
            hi[n][p] = vmlal_lane_s16(hi[n][p], vget_high_s16(wv[n][0]), a4, 0);
            lo[n][p] = vmlal_lane_s16(lo[n][p], vget_low_s16(wv[n][1]), a4, 1);
            hi[n][p] = vmlal_lane_s16(hi[n][p], vget_high_s16(wv[n][1]), a4, 1);
            lo[n][p] = vmlal_lane_s16(lo[n][p], vget_low_s16(wv[n][2]), a4, 2);
            hi[n][p] = vmlal_lane_s16(hi[n][p], vget_high_s16(wv[n][2]), a4, 2);
            lo[n][p] = vmlal_lane_s16(lo[n][p], vget_low_s16(wv[n][3]), a4, 3);
            hi[n][p] = vmlal_lane_s16(hi[n][p], vget_high_s16(wv[n][3]), a4, 3);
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

void qu8s8_conv_relu__neon(const QConvArgs& a, const PackedConv& w) {
  ATTSLAM_CHECK(w.variant == QVariant::kNeon && w.nr == 8 && (a.out_u8 != nullptr) != (a.out_i32 != nullptr));
  ForEachTile<&Tile<4, 2>, &Tile<1, 2>, &Tile<4, 1>, &Tile<1, 1>>(a, w);
}

}  // namespace attslam::kernels::cnn
