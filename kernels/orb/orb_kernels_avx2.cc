// AVX2 ORB kernels (compiled with -mavx2 only in this file). Same integers as orb_kernels_scalar.cc.
//
// Rows shorter than one vector fall back to the scalar reference; a row's last block is shifted back to end at
// x_end and recomputes a few pixels (every kernel here is idempotent on its output), so nothing reads past a row.
#include <immintrin.h>

#include <array>
#include <cstring>

#include "kernels/orb/orb_kernels.h"
#include "kernels/orb/orb_pattern.h"

namespace attslam::kernels::orb {
namespace {

inline __m256i Load(const void* p) {
  return _mm256_loadu_si256(static_cast<const __m256i*>(p));
}
inline void Store(void* p, __m256i v) {
  _mm256_storeu_si256(static_cast<__m256i*>(p), v);
}
inline __m256i Load2x128(const void* lo, const void* hi) {
  return _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(static_cast<const __m128i*>(lo))),
                                 _mm_loadu_si128(static_cast<const __m128i*>(hi)), 1);
}
// Unsigned a > b as a lane mask.
inline __m256i GreaterU8(__m256i a, __m256i b) {
  return _mm256_xor_si256(_mm256_cmpeq_epi8(_mm256_subs_epu8(a, b), _mm256_setzero_si256()), _mm256_set1_epi8(-1));
}
// Two vectors of 16 u16 (values <= 255) to 32 bytes in order.
inline __m256i PackU16(__m256i a, __m256i b) {
  return _mm256_permute4x64_epi64(_mm256_packus_epi16(a, b), 0xD8);
}

// FAST-9 score of 32 pixels (see Fast9ScoreRowFn). bright = max over arcs of the arc minimum, with the pair trick
// max(min(I_a..I_a+8), min(I_a+1..I_a+9)) = min(min(I_a+1..I_a+8), max(I_a, I_a+9)) over even a, so only the
// 8-minima at odd starts are needed; dark is the same with min and max exchanged. Saturating differences of the
// extrema equal the extrema of the saturating differences because x -> sat(x - p) is monotonic.
// `r` points at the rows y-3..y+3 (r[3] is the centre row); circle pixels are loads at constant column offsets.
// No data-dependent branch: on a textured image which blocks (and which polarity of a block) can pass the floor is
// close to random, and the mispredictions of the former early-outs (compass bound, per-polarity bound) cost more
// than the arc networks they skipped.
__attribute__((always_inline)) inline __m256i Fast9Block(const std::uint8_t* const* r, int x, __m256i floor_v) {
  const __m256i p = Load(r[3] + x);
  auto at = [&](int k) { return Load(r[kFastCircle[k & 15][1] + 3] + x + kFastCircle[k & 15][0]); };
  // One polarity at a time, reloading circle pixels (L1 hits) instead of keeping 16 vectors live.
  __m256i m4[8];
  __m256i bright = _mm256_setzero_si256();
  {
    __m256i m2[8];
    for (int j = 0; j < 8; ++j) m2[j] = _mm256_min_epu8(at(2 * j + 1), at(2 * j + 2));
    for (int j = 0; j < 8; ++j) m4[j] = _mm256_min_epu8(m2[j], m2[(j + 1) & 7]);
    for (int j = 0; j < 8; ++j) {
      const __m256i m8 = _mm256_min_epu8(m4[j], m4[(j + 2) & 7]);
      bright = _mm256_max_epu8(bright, _mm256_min_epu8(m8, _mm256_max_epu8(at(2 * j), at(2 * j + 9))));
    }
  }
  __m256i dark = _mm256_set1_epi8(-1);
  {
    __m256i m2[8];
    for (int j = 0; j < 8; ++j) m2[j] = _mm256_max_epu8(at(2 * j + 1), at(2 * j + 2));
    for (int j = 0; j < 8; ++j) m4[j] = _mm256_max_epu8(m2[j], m2[(j + 1) & 7]);
    for (int j = 0; j < 8; ++j) {
      const __m256i m8 = _mm256_max_epu8(m4[j], m4[(j + 2) & 7]);
      dark = _mm256_min_epu8(dark, _mm256_max_epu8(m8, _mm256_min_epu8(at(2 * j), at(2 * j + 9))));
    }
  }
  const __m256i s = _mm256_max_epu8(_mm256_subs_epu8(bright, p), _mm256_subs_epu8(p, dark));
  return _mm256_and_si256(s, GreaterU8(s, floor_v));
}

// Moments tables: for row offset v, bytes i = 0..31 stand for u = i - 15; inside the disc the u weight and 1.
struct MomentTables {
  alignas(32) std::int8_t u[16][32];
  alignas(32) std::int8_t one[16][32];
};
constexpr MomentTables MakeMomentTables() {
  MomentTables t{};
  for (int v = 0; v <= kHalfPatch; ++v) {
    for (int i = 0; i < 32; ++i) {
      const int u = i - kHalfPatch;
      const bool inside =
          u >= -kPatchUmax31[static_cast<std::size_t>(v)] && u <= kPatchUmax31[static_cast<std::size_t>(v)];
      t.u[v][i] = static_cast<std::int8_t>(inside ? u : 0);
      t.one[v][i] = static_cast<std::int8_t>(inside ? 1 : 0);
    }
  }
  return t;
}
constexpr MomentTables kMoments = MakeMomentTables();

// Pattern points as (x, y) int16 pairs in one int32, first and second point of each test.
struct PackedPattern {
  alignas(32) std::int32_t p1[kBriefTests];
  alignas(32) std::int32_t p2[kBriefTests];
};
constexpr std::int32_t PackXY(int x, int y) {
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(static_cast<std::uint16_t>(y)) << 16) |
                                   static_cast<std::uint16_t>(x));
}
constexpr PackedPattern MakePackedPattern() {
  PackedPattern p{};
  for (int i = 0; i < kBriefTests; ++i) {
    p.p1[i] = PackXY(kBriefPattern31[i].x1, kBriefPattern31[i].y1);
    p.p2[i] = PackXY(kBriefPattern31[i].x2, kBriefPattern31[i].y2);
  }
  return p;
}
constexpr PackedPattern kPacked = MakePackedPattern();

// Left-packing table: for a byte of lane flags, the positions of its set bits, in order.
struct PackTable {
  alignas(8) std::uint8_t index[256][8];
  std::uint8_t count[256];
};
constexpr PackTable MakePackTable() {
  PackTable t{};
  for (int m = 0; m < 256; ++m) {
    int n = 0;
    for (int b = 0; b < 8; ++b) {
      if (m & (1 << b)) t.index[m][n++] = static_cast<std::uint8_t>(b);
    }
    t.count[m] = static_cast<std::uint8_t>(n);
  }
  return t;
}
constexpr PackTable kPack = MakePackTable();

inline int HorizontalSum(__m256i v) {
  __m128i s = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4E));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xB1));
  return _mm_cvtsi128_si32(s);
}

}  // namespace

void u8_resize_h_row__avx2(const std::uint8_t* src, const ResizePlan& plan, std::int16_t* h) {
  const std::size_t groups = plan.groups.size();
  std::size_t g = 0;
  for (; g + 2 <= groups; g += 2) {
    const ResizeGroup& a = plan.groups[g];
    const ResizeGroup& b = plan.groups[g + 1];
    if (a.start < 0 || b.start < 0) break;
    const __m256i s = Load2x128(src + a.start, src + b.start);
    const __m256i pairs = _mm256_shuffle_epi8(s, Load2x128(a.index, b.index));
    Store(h + 8 * g, _mm256_maddubs_epi16(pairs, Load2x128(a.weight, b.weight)));
  }
  for (int x = static_cast<int>(8 * g); x < plan.dst_w; ++x) {
    const int x0 = plan.x0[static_cast<std::size_t>(x)], w = plan.wx[static_cast<std::size_t>(x)];
    h[x] = static_cast<std::int16_t>(src[x0] * (64 - w) + src[x0 + 1] * w);
  }
}

void s16_resize_v_row__avx2(const std::int16_t* h0, const std::int16_t* h1, int wy, int n, std::uint8_t* dst) {
  if (n < 32) {
    s16_resize_v_row__scalar(h0, h1, wy, n, dst);
    return;
  }
  const __m256i c = _mm256_set1_epi16(static_cast<std::int16_t>(wy << 9));
  const __m256i half = _mm256_set1_epi16(32);
  auto one = [&](int x) {
    const __m256i a = Load(h0 + x), b = Load(h1 + x);
    const __m256i t = _mm256_add_epi16(a, _mm256_mulhrs_epi16(_mm256_sub_epi16(b, a), c));
    return _mm256_srli_epi16(_mm256_add_epi16(t, half), 6);
  };
  for (int x = 0;; x += 32) {
    if (x > n - 32) x = n - 32;
    Store(dst + x, PackU16(one(x), one(x + 16)));
    if (x == n - 32) break;
  }
}

void u8_fast9_score_row__avx2(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, int floor,
                              std::uint8_t* out) {
  if (x_end - x_begin < 32) {
    u8_fast9_score_row__scalar(row, stride, x_begin, x_end, floor, out);
    return;
  }
  const std::uint8_t* r[7];
  for (int d = 0; d < 7; ++d) r[d] = row + (d - 3) * stride;
  const __m256i floor_v = _mm256_set1_epi8(static_cast<char>(floor));
  for (int x = x_begin;; x += 32) {
    if (x > x_end - 32) x = x_end - 32;
    Store(out + x, Fast9Block(r, x, floor_v));
    if (x == x_end - 32) break;
  }
}

void u8_column_max__avx2(const std::uint8_t* first, std::ptrdiff_t stride, int rows, int x_begin, int x_end,
                         std::uint8_t* out) {
  if (x_end - x_begin < 32 || rows < 1) {
    u8_column_max__scalar(first, stride, rows, x_begin, x_end, out);
    return;
  }
  for (int x = x_begin;; x += 32) {
    if (x > x_end - 32) x = x_end - 32;
    __m256i m = Load(first + x);
    for (int r = 1; r < rows; ++r) m = _mm256_max_epu8(m, Load(first + r * stride + x));
    Store(out + x, m);
    if (x == x_end - 32) break;
  }
}

void u8_threshold_row__avx2(std::uint8_t* row, const std::uint8_t* threshold, int x_begin, int x_end) {
  if (x_end - x_begin < 32) {
    u8_threshold_row__scalar(row, threshold, x_begin, x_end);
    return;
  }
  for (int x = x_begin;; x += 32) {
    if (x > x_end - 32) x = x_end - 32;
    const __m256i s = Load(row + x);
    Store(row + x, _mm256_and_si256(s, GreaterU8(s, Load(threshold + x))));
    if (x == x_end - 32) break;
  }
}

int u8_nms3x3_row__avx2(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, std::uint16_t* xs) {
  if (x_end - x_begin < 32) return u8_nms3x3_row__scalar(row, stride, x_begin, x_end, xs);
  int n = 0;
  int done = x_begin;  // pixels before this were reported already
  // No data-dependent branch: whether a block holds a corner is close to a coin flip on a textured image, and the
  // mispredictions cost more than the suppression of an empty block.
  for (int x = x_begin;; x += 32) {
    if (x > x_end - 32) x = x_end - 32;
    const __m256i c = Load(row + x);
    const std::uint8_t* up = row - stride + x;
    const std::uint8_t* down = row + stride + x;
    __m256i m = _mm256_max_epu8(Load(row + x - 1), Load(row + x + 1));
    m = _mm256_max_epu8(m, _mm256_max_epu8(Load(up - 1), Load(up)));
    m = _mm256_max_epu8(m, _mm256_max_epu8(Load(up + 1), Load(down - 1)));
    m = _mm256_max_epu8(m, _mm256_max_epu8(Load(down), Load(down + 1)));
    std::uint32_t bits = static_cast<std::uint32_t>(_mm256_movemask_epi8(GreaterU8(c, m)));
    bits &= ~0u << (done - x);  // done - x is in [0, 32): 0 except on the shifted last block
    // Branch-free left-pack, 8 lanes per step: a loop over set bits mispredicts on every corner.
    for (int q = 0; q < 4; ++q) {
      const unsigned byte = (bits >> (8 * q)) & 0xff;
      std::uint64_t packed;
      std::memcpy(&packed, kPack.index[byte], 8);
      const __m128i idx = _mm_cvtepu8_epi16(_mm_cvtsi64_si128(static_cast<long long>(packed)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(xs + n),
                       _mm_add_epi16(idx, _mm_set1_epi16(static_cast<std::int16_t>(x + 8 * q))));
      n += kPack.count[byte];
    }
    done = x + 32;
    if (x == x_end - 32) break;
  }
  return n;
}

void u8_gauss7_row__avx2(const std::uint8_t* const rows[7], int width, std::uint16_t* tmp, std::uint8_t* dst) {
  if (width < 32) {
    u8_gauss7_row__scalar(rows, width, tmp, dst);
    return;
  }
  std::uint16_t* v = tmp + 3;
  // Vertical: PMADDUBSW on interleaved row pairs; each pair sum stays below 2^15 (255 * 103), the total below 2^16.
  const __m256i w01 = _mm256_set1_epi16(static_cast<std::int16_t>(kGauss7[0] | (kGauss7[1] << 8)));
  const __m256i w23 = _mm256_set1_epi16(static_cast<std::int16_t>(kGauss7[2] | (kGauss7[3] << 8)));
  const __m256i w45 = _mm256_set1_epi16(static_cast<std::int16_t>(kGauss7[4] | (kGauss7[5] << 8)));
  const __m256i w6 = _mm256_set1_epi16(static_cast<std::int16_t>(kGauss7[6]));
  const __m256i zero = _mm256_setzero_si256();
  for (int x = 0;; x += 32) {
    if (x > width - 32) x = width - 32;
    const __m256i r0 = Load(rows[0] + x), r1 = Load(rows[1] + x), r2 = Load(rows[2] + x), r3 = Load(rows[3] + x);
    const __m256i r4 = Load(rows[4] + x), r5 = Load(rows[5] + x), r6 = Load(rows[6] + x);
    const __m256i lo = _mm256_add_epi16(_mm256_add_epi16(_mm256_maddubs_epi16(_mm256_unpacklo_epi8(r0, r1), w01),
                                                         _mm256_maddubs_epi16(_mm256_unpacklo_epi8(r2, r3), w23)),
                                        _mm256_add_epi16(_mm256_maddubs_epi16(_mm256_unpacklo_epi8(r4, r5), w45),
                                                         _mm256_maddubs_epi16(_mm256_unpacklo_epi8(r6, zero), w6)));
    const __m256i hi = _mm256_add_epi16(_mm256_add_epi16(_mm256_maddubs_epi16(_mm256_unpackhi_epi8(r0, r1), w01),
                                                         _mm256_maddubs_epi16(_mm256_unpackhi_epi8(r2, r3), w23)),
                                        _mm256_add_epi16(_mm256_maddubs_epi16(_mm256_unpackhi_epi8(r4, r5), w45),
                                                         _mm256_maddubs_epi16(_mm256_unpackhi_epi8(r6, zero), w6)));
    // unpack works per 128-bit lane: lo = pixels 0-7 | 16-23, hi = 8-15 | 24-31.
    Store(v + x, _mm256_permute2x128_si256(lo, hi, 0x20));
    Store(v + x + 16, _mm256_permute2x128_si256(lo, hi, 0x31));
    if (x == width - 32) break;
  }
  for (int j = 1; j <= 3; ++j) {
    v[-j] = v[j];
    v[width - 1 + j] = v[width - 1 - j];
  }
  // Horizontal: (v g) >> 8 is PMULHUW by g << 8.
  __m256i g[7];
  for (int j = 0; j < 7; ++j) g[j] = _mm256_set1_epi16(static_cast<std::int16_t>(kGauss7[j] << 8));
  const __m256i round = _mm256_set1_epi16(128);
  auto sixteen = [&](int x) {
    const std::uint16_t* s = v + x - 3;
    __m256i sum = _mm256_add_epi16(_mm256_mulhi_epu16(Load(s), g[0]), _mm256_mulhi_epu16(Load(s + 1), g[1]));
    sum = _mm256_add_epi16(
        sum, _mm256_add_epi16(_mm256_mulhi_epu16(Load(s + 2), g[2]), _mm256_mulhi_epu16(Load(s + 3), g[3])));
    sum = _mm256_add_epi16(
        sum, _mm256_add_epi16(_mm256_mulhi_epu16(Load(s + 4), g[4]), _mm256_mulhi_epu16(Load(s + 5), g[5])));
    sum = _mm256_add_epi16(sum, _mm256_mulhi_epu16(Load(s + 6), g[6]));
    return _mm256_srli_epi16(_mm256_add_epi16(sum, round), 8);
  };
  for (int x = 0;; x += 32) {
    if (x > width - 32) x = width - 32;
    Store(dst + x, PackU16(sixteen(x), sixteen(x + 16)));
    if (x == width - 32) break;
  }
}

void u8_moments31__avx2(const std::uint8_t* image, std::ptrdiff_t stride, const std::int32_t* xy, int n,
                        std::int32_t* m) {
  const __m256i ones16 = _mm256_set1_epi16(1);
  for (int i = 0; i < n; ++i) {
    const std::uint8_t* c = image + xy[2 * i + 1] * stride + xy[2 * i] - kHalfPatch;
    const __m256i r0 = Load(c);
    __m256i acc10 = _mm256_madd_epi16(_mm256_maddubs_epi16(r0, Load(kMoments.u[0])), ones16);
    __m256i acc01 = _mm256_setzero_si256();
    for (int v = 1; v <= kHalfPatch; ++v) {
      const __m256i plus = Load(c + v * stride), minus = Load(c - v * stride);
      const __m256i uw = Load(kMoments.u[v]), one = Load(kMoments.one[v]);
      const __m256i s10 = _mm256_add_epi16(_mm256_maddubs_epi16(plus, uw), _mm256_maddubs_epi16(minus, uw));
      acc10 = _mm256_add_epi32(acc10, _mm256_madd_epi16(s10, ones16));
      const __m256i d01 = _mm256_sub_epi16(_mm256_maddubs_epi16(plus, one), _mm256_maddubs_epi16(minus, one));
      acc01 = _mm256_add_epi32(acc01, _mm256_madd_epi16(d01, _mm256_set1_epi16(static_cast<std::int16_t>(v))));
    }
    m[2 * i] = HorizontalSum(acc10);
    m[2 * i + 1] = HorizontalSum(acc01);
  }
}

void u8_brief256__avx2(const std::uint8_t* image, std::ptrdiff_t stride, const BriefJob* jobs, int n,
                       std::uint8_t* descriptors) {
  // Offsets of the rotated pattern in SIMD (PMADDWD of (x, y) pairs), then byte loads: on the EPYC (Zen) cores
  // this is faster than VPGATHERDD, and it reads only the sampled bytes.
  const __m256i bias = _mm256_set1_epi32(1 << (kRotationShift - 1));
  const __m256i stride_v = _mm256_set1_epi32(static_cast<std::int32_t>(stride));
  const __m256i flip = _mm256_set1_epi8(static_cast<char>(0x80));
  alignas(32) std::int32_t off1[kBriefTests], off2[kBriefTests];
  alignas(32) std::uint8_t a[kBriefTests], b[kBriefTests];
  for (int j = 0; j < n; ++j) {
    const BriefJob& job = jobs[j];
    const std::uint8_t* center = image + job.y * stride + job.x;
    // madd of (x, y) pairs: dx = x c + y (-s), dy = x s + y c.
    const __m256i wdx = _mm256_set1_epi32(PackXY(job.c, -job.s));
    const __m256i wdy = _mm256_set1_epi32(PackXY(job.s, job.c));
    auto offsets = [&](const std::int32_t* points, std::int32_t* out) {
      for (int t = 0; t < kBriefTests; t += 8) {
        const __m256i p = _mm256_load_si256(reinterpret_cast<const __m256i*>(points + t));
        const __m256i dx = _mm256_srai_epi32(_mm256_add_epi32(_mm256_madd_epi16(p, wdx), bias), kRotationShift);
        const __m256i dy = _mm256_srai_epi32(_mm256_add_epi32(_mm256_madd_epi16(p, wdy), bias), kRotationShift);
        _mm256_store_si256(reinterpret_cast<__m256i*>(out + t), _mm256_add_epi32(_mm256_mullo_epi32(dy, stride_v), dx));
      }
    };
    offsets(kPacked.p1, off1);
    offsets(kPacked.p2, off2);
    for (int t = 0; t < kBriefTests; ++t) {
      a[t] = center[off1[t]];
      b[t] = center[off2[t]];
    }
    std::uint8_t* desc = descriptors + 32 * j;
    for (int t = 0; t < kBriefTests; t += 32) {
      // Unsigned a < b as a signed compare after flipping the top bit.
      const __m256i va = _mm256_xor_si256(_mm256_load_si256(reinterpret_cast<const __m256i*>(a + t)), flip);
      const __m256i vb = _mm256_xor_si256(_mm256_load_si256(reinterpret_cast<const __m256i*>(b + t)), flip);
      const std::uint32_t bits = static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpgt_epi8(vb, va)));
      std::memcpy(desc + t / 8, &bits, 4);
    }
  }
}

}  // namespace attslam::kernels::orb
