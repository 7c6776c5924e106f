// NEON versions of the non-conv int8 ops (qu8_conv.h). Pool and upsample work on 16 / 8 channel chunks of a pixel
// with scalar tails (pixel strides are arbitrary and bytes past c are never touched). The lambda's dots use UMULL
// (u8 x u8 -> u16, 255^2 < 2^16) and UADALP into u32 lanes: exact. The EMA runs the scalar expression lane-wise:
// SCVTF, FMUL, FMUL, FMUL, FADD (never FMLA: -ffp-contract=off), FMUL, FRINTI (current rounding mode, as
// nearbyint), then the clamp: bit-identical to scalar.
#include <arm_neon.h>

#include "kernels/cnn/qu8_ops_internal.h"

namespace attslam::kernels::cnn {

void u8_maxpool2x2__neon(const std::uint8_t* in, std::size_t irs, std::size_t ips, int h, int w, int c,
                         std::uint8_t* out, std::size_t ors, std::size_t ops) {
  for (int y = 0; y < h / 2; ++y) {
    for (int x = 0; x < w / 2; ++x) {
      const std::uint8_t* p = in + 2 * y * irs + 2 * x * ips;
      const std::uint8_t *p1 = p + ips, *p2 = p + irs, *p3 = p + irs + ips;
      std::uint8_t* o = out + y * ors + x * ops;
      int ch = 0;
      for (; ch + 16 <= c; ch += 16) {
        vst1q_u8(o + ch, vmaxq_u8(vmaxq_u8(vld1q_u8(p + ch), vld1q_u8(p1 + ch)),
                                  vmaxq_u8(vld1q_u8(p2 + ch), vld1q_u8(p3 + ch))));
      }
      for (; ch + 8 <= c; ch += 8) {
        vst1_u8(o + ch,
                vmax_u8(vmax_u8(vld1_u8(p + ch), vld1_u8(p1 + ch)), vmax_u8(vld1_u8(p2 + ch), vld1_u8(p3 + ch))));
      }
      for (; ch < c; ++ch) o[ch] = std::max(std::max(p[ch], p1[ch]), std::max(p2[ch], p3[ch]));
    }
  }
}

void u8_upsample2x__neon(const std::uint8_t* in, std::size_t irs, std::size_t ips, int h, int w, int c,
                         std::uint8_t* out, std::size_t ors, std::size_t ops) {
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = in + y * irs + x * ips;
      std::uint8_t* o[4];
      o[0] = out + 2 * y * ors + 2 * x * ops, o[1] = o[0] + ops, o[2] = o[0] + ors, o[3] = o[2] + ops;
      int ch = 0;
      for (; ch + 16 <= c; ch += 16) {
        const uint8x16_t v = vld1q_u8(p + ch);
        for (std::uint8_t* q : o) vst1q_u8(q + ch, v);
      }
      for (; ch + 8 <= c; ch += 8) {
        const uint8x8_t v = vld1_u8(p + ch);
        for (std::uint8_t* q : o) vst1_u8(q + ch, v);
      }
      for (; ch < c; ++ch) {
        for (std::uint8_t* q : o) q[ch] = p[ch];
      }
    }
  }
}

float qu8_similarity_lambda__neon(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c, int d) {
  auto energy = [c](const std::uint8_t* p) {
    uint32x4_t s = vdupq_n_u32(0);
    int ch = 0;
    for (; ch + 16 <= c; ch += 16) {
      const uint8x16_t v = vld1q_u8(p + ch);
      s = vpadalq_u16(s, vmull_u8(vget_low_u8(v), vget_low_u8(v)));
      s = vpadalq_u16(s, vmull_high_u8(v, v));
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
      s = vpadalq_u16(s, vmull_u8(vget_low_u8(u), vget_low_u8(v)));
      s = vpadalq_u16(s, vmull_high_u8(u, v));
      e = vpadalq_u16(e, vmull_u8(vget_low_u8(v), vget_low_u8(v)));
      e = vpadalq_u16(e, vmull_high_u8(v, v));
    }
    std::int64_t rs = vaddvq_u32(s), re = vaddvq_u32(e);
    for (; ch < c; ++ch) rs += static_cast<std::int32_t>(p[ch]) * q[ch], re += static_cast<std::int32_t>(q[ch]) * q[ch];
    *pq = rs, *qq = re;
  };
  return SimilarityLambda(a, b, h, w, c, d, energy, cross);
}

void qs32_ema_relu_qu8__neon(const std::int32_t* acc, const float* acc_scale, int h, int w, int c, float beta,
                             float inv_out_scale, float* state, std::uint8_t* out, std::size_t ors, std::size_t ops) {
  const float omb = 1.0f - beta;
  const float32x4_t vb = vdupq_n_f32(beta), vomb = vdupq_n_f32(omb), vinv = vdupq_n_f32(inv_out_scale);
  const float32x4_t lo = vdupq_n_f32(0.0f), hi = vdupq_n_f32(255.0f);
  auto four = [&](std::size_t j, int ch) {
    const float32x4_t xv = vmulq_f32(vcvtq_f32_s32(vld1q_s32(acc + j)), vld1q_f32(acc_scale + ch));
    const float32x4_t s = vaddq_f32(vmulq_f32(vb, xv), vmulq_f32(vomb, vld1q_f32(state + j)));
    vst1q_f32(state + j, s);
    // FMAX / FMIN equal std::clamp on NaN-free values (-0 becomes +0, which converts to the same byte).
    return vcvtq_u32_f32(vminq_f32(vmaxq_f32(vrndiq_f32(vmulq_f32(s, vinv)), lo), hi));
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * w + x) * c;
      std::uint8_t* o = out + y * ors + x * ops;
      int ch = 0;
      for (; ch + 8 <= c; ch += 8) {
        const uint32x4_t q0 = four(i + ch, ch), q1 = four(i + ch + 4, ch + 4);
        vst1_u8(o + ch, vmovn_u16(vcombine_u16(vmovn_u32(q0), vmovn_u32(q1))));
      }
      for (; ch < c; ++ch) o[ch] = EmaReluOne(acc[i + ch], acc_scale[ch], beta, omb, inv_out_scale, &state[i + ch]);
    }
  }
}

}  // namespace attslam::kernels::cnn
