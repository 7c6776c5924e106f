// NEON ORB kernels (aarch64 baseline ASIMD). Same integers as orb_kernels_scalar.cc.
//
// Rows shorter than one vector fall back to the scalar reference; a row's last block is shifted back to end at
// x_end and recomputes a few pixels (every kernel here is idempotent on its output), so nothing reads past a row.
#include <arm_neon.h>

#include <array>
#include <cstring>

#include "kernels/orb/orb_kernels.h"
#include "kernels/orb/orb_pattern.h"

namespace attslam::kernels::orb {
namespace {

inline bool AllZero(uint8x16_t v) {
  return vmaxvq_u8(v) == 0;
}

// 4 bits per lane of a 0x00/0xff byte mask, lane i at bits 4i..4i+3.
inline std::uint64_t NibbleMask(uint8x16_t mask) {
  return vget_lane_u64(vreinterpret_u64_u8(vshrn_n_u16(vreinterpretq_u16_u8(mask), 4)), 0);
}

// FAST-9 score of 16 pixels; the network of the AVX2 variant (pair trick over even starts, see there).
inline uint8x16_t Fast9Block(const std::uint8_t* c, const std::ptrdiff_t* off, uint8x16_t floor_v) {
  uint8x16_t I[16];
  for (int k = 0; k < 16; ++k) I[k] = vld1q_u8(c + off[k]);
  const uint8x16_t p = vld1q_u8(c);
  uint8x16_t ubb = vmaxq_u8(I[0], I[8]), ubd = vminq_u8(I[0], I[8]);
  for (int k = 1; k < 8; ++k) {
    ubb = vminq_u8(ubb, vmaxq_u8(I[k], I[k + 8]));
    ubd = vmaxq_u8(ubd, vminq_u8(I[k], I[k + 8]));
  }
  // A polarity whose bound stays at or below the floor in every lane cannot decide any output: skip its network.
  const bool bright_needed = !AllZero(vqsubq_u8(vqsubq_u8(ubb, p), floor_v));
  const bool dark_needed = !AllZero(vqsubq_u8(vqsubq_u8(p, ubd), floor_v));
  if (!bright_needed && !dark_needed) return vdupq_n_u8(0);
  uint8x16_t bright = vdupq_n_u8(0), dark = vdupq_n_u8(255);
  if (bright_needed) {
    uint8x16_t mn2[8], mn4[8];
    for (int j = 0; j < 8; ++j) mn2[j] = vminq_u8(I[2 * j + 1], I[(2 * j + 2) & 15]);
    for (int j = 0; j < 8; ++j) mn4[j] = vminq_u8(mn2[j], mn2[(j + 1) & 7]);
    for (int j = 0; j < 8; ++j) {
      const uint8x16_t mn8 = vminq_u8(mn4[j], mn4[(j + 2) & 7]);
      bright = vmaxq_u8(bright, vminq_u8(mn8, vmaxq_u8(I[2 * j], I[(2 * j + 9) & 15])));
    }
  }
  if (dark_needed) {
    uint8x16_t mx2[8], mx4[8];
    for (int j = 0; j < 8; ++j) mx2[j] = vmaxq_u8(I[2 * j + 1], I[(2 * j + 2) & 15]);
    for (int j = 0; j < 8; ++j) mx4[j] = vmaxq_u8(mx2[j], mx2[(j + 1) & 7]);
    for (int j = 0; j < 8; ++j) {
      const uint8x16_t mx8 = vmaxq_u8(mx4[j], mx4[(j + 2) & 7]);
      dark = vminq_u8(dark, vmaxq_u8(mx8, vminq_u8(I[2 * j], I[(2 * j + 9) & 15])));
    }
  }
  const uint8x16_t s = vmaxq_u8(vqsubq_u8(bright, p), vqsubq_u8(p, dark));
  return vandq_u8(s, vcgtq_u8(s, floor_v));
}

// Circular patch masks for the moments: byte i of row v stands for u = i - 15.
struct MomentTables {
  std::uint8_t mask[16][32];
  std::int16_t u[32];
};
constexpr MomentTables MakeMomentTables() {
  MomentTables t{};
  for (int v = 0; v <= kHalfPatch; ++v) {
    for (int i = 0; i < 32; ++i) {
      const int u = i - kHalfPatch;
      const int d = kPatchUmax31[static_cast<std::size_t>(v)];
      t.mask[v][i] = static_cast<std::uint8_t>(u >= -d && u <= d ? 0xff : 0);
    }
  }
  for (int i = 0; i < 32; ++i) t.u[i] = static_cast<std::int16_t>(i - kHalfPatch);
  return t;
}
constexpr MomentTables kMoments = MakeMomentTables();

struct SplitPattern {
  std::int32_t x1[kBriefTests], y1[kBriefTests], x2[kBriefTests], y2[kBriefTests];
};
constexpr SplitPattern MakeSplitPattern() {
  SplitPattern p{};
  for (int i = 0; i < kBriefTests; ++i) {
    p.x1[i] = kBriefPattern31[i].x1;
    p.y1[i] = kBriefPattern31[i].y1;
    p.x2[i] = kBriefPattern31[i].x2;
    p.y2[i] = kBriefPattern31[i].y2;
  }
  return p;
}
constexpr SplitPattern kSplit = MakeSplitPattern();

}  // namespace

void u8_resize_h_row__neon(const std::uint8_t* src, const ResizePlan& plan, std::int16_t* h) {
  const std::size_t groups = plan.groups.size();
  std::size_t g = 0;
  for (; g < groups; ++g) {
    const ResizeGroup& a = plan.groups[g];
    if (a.start < 0) break;
    const uint8x16_t pairs = vqtbl1q_u8(vld1q_u8(src + a.start), vld1q_u8(a.index));
    const uint8x16_t w = vreinterpretq_u8_s8(vld1q_s8(a.weight));  // 0..64
    const uint16x8_t lo = vmull_u8(vget_low_u8(pairs), vget_low_u8(w));
    const uint16x8_t hi = vmull_high_u8(pairs, w);
    vst1q_s16(h + 8 * g, vreinterpretq_s16_u16(vpaddq_u16(lo, hi)));
  }
  for (int x = static_cast<int>(8 * g); x < plan.dst_w; ++x) {
    const int x0 = plan.x0[static_cast<std::size_t>(x)], w = plan.wx[static_cast<std::size_t>(x)];
    h[x] = static_cast<std::int16_t>(src[x0] * (64 - w) + src[x0 + 1] * w);
  }
}

void s16_resize_v_row__neon(const std::int16_t* h0, const std::int16_t* h1, int wy, int n, std::uint8_t* dst) {
  if (n < 16) {
    s16_resize_v_row__scalar(h0, h1, wy, n, dst);
    return;
  }
  // SQRDMULH: (2 d c + 2^15) >> 16 = ((d c >> 14) + 1) >> 1, the rounding of the reference.
  const int16x8_t c = vdupq_n_s16(static_cast<std::int16_t>(wy << 9));
  auto eight = [&](int x) {
    const int16x8_t a = vld1q_s16(h0 + x), b = vld1q_s16(h1 + x);
    const int16x8_t t = vaddq_s16(a, vqrdmulhq_s16(vsubq_s16(b, a), c));
    return vqmovun_s16(vshrq_n_s16(vaddq_s16(t, vdupq_n_s16(32)), 6));
  };
  for (int x = 0;; x += 16) {
    if (x > n - 16) x = n - 16;
    vst1q_u8(dst + x, vcombine_u8(eight(x), eight(x + 8)));
    if (x == n - 16) break;
  }
}

void u8_fast9_score_row__neon(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, int floor,
                              std::uint8_t* out) {
  if (x_end - x_begin < 16) {
    u8_fast9_score_row__scalar(row, stride, x_begin, x_end, floor, out);
    return;
  }
  std::ptrdiff_t off[16];
  for (int k = 0; k < 16; ++k) off[k] = kFastCircle[k][1] * stride + kFastCircle[k][0];
  const uint8x16_t floor_v = vdupq_n_u8(static_cast<std::uint8_t>(floor));
  for (int x = x_begin;; x += 16) {
    if (x > x_end - 16) x = x_end - 16;
    vst1q_u8(out + x, Fast9Block(row + x, off, floor_v));
    if (x == x_end - 16) break;
  }
}

void u8_column_max__neon(const std::uint8_t* first, std::ptrdiff_t stride, int rows, int x_begin, int x_end,
                         std::uint8_t* out) {
  if (x_end - x_begin < 16 || rows < 1) {
    u8_column_max__scalar(first, stride, rows, x_begin, x_end, out);
    return;
  }
  for (int x = x_begin;; x += 16) {
    if (x > x_end - 16) x = x_end - 16;
    uint8x16_t m = vld1q_u8(first + x);
    for (int r = 1; r < rows; ++r) m = vmaxq_u8(m, vld1q_u8(first + r * stride + x));
    vst1q_u8(out + x, m);
    if (x == x_end - 16) break;
  }
}

void u8_threshold_row__neon(std::uint8_t* row, const std::uint8_t* threshold, int x_begin, int x_end) {
  if (x_end - x_begin < 16) {
    u8_threshold_row__scalar(row, threshold, x_begin, x_end);
    return;
  }
  for (int x = x_begin;; x += 16) {
    if (x > x_end - 16) x = x_end - 16;
    const uint8x16_t s = vld1q_u8(row + x);
    vst1q_u8(row + x, vandq_u8(s, vcgtq_u8(s, vld1q_u8(threshold + x))));
    if (x == x_end - 16) break;
  }
}

int u8_nms3x3_row__neon(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, std::uint16_t* xs) {
  if (x_end - x_begin < 16) return u8_nms3x3_row__scalar(row, stride, x_begin, x_end, xs);
  int n = 0;
  int done = x_begin;
  for (int x = x_begin;; x += 16) {
    if (x > x_end - 16) x = x_end - 16;
    const uint8x16_t c = vld1q_u8(row + x);
    if (!AllZero(c)) {
      const std::uint8_t* up = row - stride + x;
      const std::uint8_t* down = row + stride + x;
      uint8x16_t m = vmaxq_u8(vld1q_u8(row + x - 1), vld1q_u8(row + x + 1));
      m = vmaxq_u8(m, vmaxq_u8(vld1q_u8(up - 1), vld1q_u8(up)));
      m = vmaxq_u8(m, vmaxq_u8(vld1q_u8(up + 1), vld1q_u8(down - 1)));
      m = vmaxq_u8(m, vmaxq_u8(vld1q_u8(down), vld1q_u8(down + 1)));
      std::uint64_t bits = NibbleMask(vcgtq_u8(c, m)) & 0x1111111111111111ull;
      if (done > x) bits &= ~0ull << (4 * (done - x));
      while (bits != 0) {
        xs[n++] = static_cast<std::uint16_t>(x + (__builtin_ctzll(bits) >> 2));
        bits &= bits - 1;
      }
    }
    done = x + 16;
    if (x == x_end - 16) break;
  }
  return n;
}

void u8_gauss7_row__neon(const std::uint8_t* const rows[7], int width, std::uint16_t* tmp, std::uint8_t* dst) {
  if (width < 16) {
    u8_gauss7_row__scalar(rows, width, tmp, dst);
    return;
  }
  std::uint16_t* v = tmp + 3;
  for (int x = 0;; x += 16) {
    if (x > width - 16) x = width - 16;
    uint8x16_t r = vld1q_u8(rows[0] + x);
    uint16x8_t lo = vmull_u8(vget_low_u8(r), vdup_n_u8(kGauss7[0]));
    uint16x8_t hi = vmull_high_u8(r, vdupq_n_u8(kGauss7[0]));
    for (int j = 1; j < 7; ++j) {
      r = vld1q_u8(rows[j] + x);
      lo = vmlal_u8(lo, vget_low_u8(r), vdup_n_u8(static_cast<std::uint8_t>(kGauss7[j])));
      hi = vmlal_high_u8(hi, r, vdupq_n_u8(static_cast<std::uint8_t>(kGauss7[j])));
    }
    vst1q_u16(v + x, lo);
    vst1q_u16(v + x + 8, hi);
    if (x == width - 16) break;
  }
  for (int j = 1; j <= 3; ++j) {
    v[-j] = v[j];
    v[width - 1 + j] = v[width - 1 - j];
  }
  auto eight = [&](int x) {
    const std::uint16_t* s = v + x - 3;
    uint16x8_t sum = vdupq_n_u16(0);
    for (int j = 0; j < 7; ++j) {
      const uint16x8_t a = vld1q_u16(s + j);
      const std::uint16_t g = static_cast<std::uint16_t>(kGauss7[j]);
      // (a g) >> 8, exact in 32 bits.
      sum =
          vaddq_u16(sum, vshrn_high_n_u32(vshrn_n_u32(vmull_n_u16(vget_low_u16(a), g), 8), vmull_high_n_u16(a, g), 8));
    }
    return vrshrn_n_u16(sum, 8);  // (sum + 128) >> 8
  };
  for (int x = 0;; x += 16) {
    if (x > width - 16) x = width - 16;
    vst1q_u8(dst + x, vcombine_u8(eight(x), eight(x + 8)));
    if (x == width - 16) break;
  }
}

void u8_moments31__neon(const std::uint8_t* image, std::ptrdiff_t stride, const std::int32_t* xy, int n,
                        std::int32_t* m) {
  for (int i = 0; i < n; ++i) {
    const std::uint8_t* c = image + xy[2 * i + 1] * stride + xy[2 * i] - kHalfPatch;
    // Column sums over the disc (<= 31 * 255, u16) give m10 = sum_u u col[u]; row sums give m01.
    const uint8x16_t k0 = vld1q_u8(kMoments.mask[0]), k1 = vld1q_u8(kMoments.mask[0] + 16);
    const uint8x16_t a0 = vandq_u8(vld1q_u8(c), k0), a1 = vandq_u8(vld1q_u8(c + 16), k1);
    uint16x8_t col0 = vmovl_u8(vget_low_u8(a0)), col1 = vmovl_high_u8(a0);
    uint16x8_t col2 = vmovl_u8(vget_low_u8(a1)), col3 = vmovl_high_u8(a1);
    int32x4_t acc01 = vdupq_n_s32(0);
    for (int v = 1; v <= kHalfPatch; ++v) {
      const uint8x16_t m0 = vld1q_u8(kMoments.mask[v]), m1 = vld1q_u8(kMoments.mask[v] + 16);
      const uint8x16_t p0 = vandq_u8(vld1q_u8(c + v * stride), m0), p1 = vandq_u8(vld1q_u8(c + v * stride + 16), m1);
      const uint8x16_t q0 = vandq_u8(vld1q_u8(c - v * stride), m0), q1 = vandq_u8(vld1q_u8(c - v * stride + 16), m1);
      col0 = vaddq_u16(col0, vaddl_u8(vget_low_u8(p0), vget_low_u8(q0)));
      col1 = vaddq_u16(col1, vaddl_high_u8(p0, q0));
      col2 = vaddq_u16(col2, vaddl_u8(vget_low_u8(p1), vget_low_u8(q1)));
      col3 = vaddq_u16(col3, vaddl_high_u8(p1, q1));
      const int16x8_t d = vreinterpretq_s16_u16(
          vsubq_u16(vaddq_u16(vpaddlq_u8(p0), vpaddlq_u8(p1)), vaddq_u16(vpaddlq_u8(q0), vpaddlq_u8(q1))));
      acc01 = vmlal_n_s16(acc01, vget_low_s16(d), static_cast<std::int16_t>(v));
      acc01 = vmlal_high_n_s16(acc01, d, static_cast<std::int16_t>(v));
    }
    int32x4_t acc10 = vmull_s16(vget_low_s16(vreinterpretq_s16_u16(col0)), vld1_s16(kMoments.u));
    acc10 = vmlal_high_s16(acc10, vreinterpretq_s16_u16(col0), vld1q_s16(kMoments.u));
    acc10 = vmlal_s16(acc10, vget_low_s16(vreinterpretq_s16_u16(col1)), vld1_s16(kMoments.u + 8));
    acc10 = vmlal_high_s16(acc10, vreinterpretq_s16_u16(col1), vld1q_s16(kMoments.u + 8));
    acc10 = vmlal_s16(acc10, vget_low_s16(vreinterpretq_s16_u16(col2)), vld1_s16(kMoments.u + 16));
    acc10 = vmlal_high_s16(acc10, vreinterpretq_s16_u16(col2), vld1q_s16(kMoments.u + 16));
    acc10 = vmlal_s16(acc10, vget_low_s16(vreinterpretq_s16_u16(col3)), vld1_s16(kMoments.u + 24));
    acc10 = vmlal_high_s16(acc10, vreinterpretq_s16_u16(col3), vld1q_s16(kMoments.u + 24));
    m[2 * i] = vaddvq_s32(acc10);
    m[2 * i + 1] = vaddvq_s32(acc01);
  }
}

void u8_brief256__neon(const std::uint8_t* image, std::ptrdiff_t stride, const BriefJob* jobs, int n,
                       std::uint8_t* descriptors) {
  alignas(16) std::int32_t off1[kBriefTests], off2[kBriefTests];
  alignas(16) std::uint8_t a[kBriefTests], b[kBriefTests];
  const int32x4_t bias = vdupq_n_s32(1 << (kRotationShift - 1));
  const int32x4_t stride_v = vdupq_n_s32(static_cast<std::int32_t>(stride));
  static constexpr std::uint8_t kBitWeights[16] = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};
  const uint8x16_t bit_weights = vld1q_u8(kBitWeights);
  for (int j = 0; j < n; ++j) {
    const BriefJob& job = jobs[j];
    const std::uint8_t* center = image + job.y * stride + job.x;
    const int32x4_t c = vdupq_n_s32(job.c), s = vdupq_n_s32(job.s);
    auto offsets = [&](const std::int32_t* xs, const std::int32_t* ys, std::int32_t* out) {
      for (int t = 0; t < kBriefTests; t += 4) {
        const int32x4_t x = vld1q_s32(xs + t), y = vld1q_s32(ys + t);
        const int32x4_t dx = vshrq_n_s32(vaddq_s32(vmlsq_s32(vmulq_s32(x, c), y, s), bias), kRotationShift);
        const int32x4_t dy = vshrq_n_s32(vaddq_s32(vmlaq_s32(vmulq_s32(x, s), y, c), bias), kRotationShift);
        vst1q_s32(out + t, vmlaq_s32(dx, dy, stride_v));
      }
    };
    offsets(kSplit.x1, kSplit.y1, off1);
    offsets(kSplit.x2, kSplit.y2, off2);
    for (int t = 0; t < kBriefTests; ++t) {
      a[t] = center[off1[t]];
      b[t] = center[off2[t]];
    }
    std::uint8_t* desc = descriptors + 32 * j;
    for (int t = 0; t < kBriefTests; t += 32) {
      // Per 16 tests: mask & bit weight, then three pairwise adds fold each 8 lanes into one byte.
      const uint8x16_t w0 = vandq_u8(vcltq_u8(vld1q_u8(a + t), vld1q_u8(b + t)), bit_weights);
      const uint8x16_t w1 = vandq_u8(vcltq_u8(vld1q_u8(a + t + 16), vld1q_u8(b + t + 16)), bit_weights);
      uint8x16_t folded = vpaddq_u8(w0, w1);  // 16 sums of 2
      folded = vpaddq_u8(folded, folded);     // 8 sums of 4 (twice)
      folded = vpaddq_u8(folded, folded);     // 4 sums of 8
      const std::uint32_t word = vgetq_lane_u32(vreinterpretq_u32_u8(folded), 0);
      std::memcpy(desc + t / 8, &word, 4);
    }
  }
}

}  // namespace attslam::kernels::orb
