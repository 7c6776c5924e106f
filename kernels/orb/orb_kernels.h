// The hot loops of ORB extraction, one function per contract, with a scalar reference and AVX2 / NEON variants.
//
// Every kernel is integer arithmetic with a defined rounding, so every ISA returns exactly what the scalar
// reference returns (tests sweep widths, offsets and random images). Floating point (angles, cos/sin, keypoint
// coordinates) lives in the shared driver, which is the same machine code whatever the ISA.
//
// Memory contract shared by all kernels: rows are addressed as `row + x` for x in [x_begin, x_end); a kernel reads
// only the pixels its formula names (never past the end of a row or image), so it may run on a caller's image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/common/isa.h"

namespace attslam::kernels::orb {

// Bilinear resampling plan from src_w x src_h to dst_w x dst_h in fixed point, built once per size pair.
//   horizontal: h[x] = s[x0] (64 - wx) + s[x0 + 1] wx            (Q6, <= 16320)
//   vertical:   t = h0 + (((h1 - h0) (wy << 9) >> 14) + 1) >> 1   (the rounding of x86 PMULHRSW / ARM SQRDMULH)
//               d = (t + 32) >> 6
// with 0 <= x0 <= src_w - 2, wx in [0, 64], wy in [0, 63]; source coordinates follow the pixel-centre convention
// (x + 0.5) src_w / dst_w - 0.5. `groups` packs 8 outputs each for byte shuffles: the 16 source bytes from `start`
// hold every tap of the group; start < 0 marks a group the SIMD paths compute with the formula above instead.
struct ResizeGroup {
  std::int32_t start = -1;
  std::uint8_t index[16] = {};  // (a, b) byte pairs relative to start: a = x0 - start, b = a + 1
  std::int8_t weight[16] = {};  // (64 - wx, wx) pairs
};
struct ResizePlan {
  int src_w = 0, src_h = 0, dst_w = 0, dst_h = 0;
  std::vector<std::int32_t> x0;
  std::vector<std::uint8_t> wx;
  std::vector<std::int32_t> y0, y1;
  std::vector<std::int16_t> wy;
  std::vector<ResizeGroup> groups;  // dst_w / 8 of them; the dst_w % 8 tail uses the formula
};
ResizePlan BuildResizePlan(int src_w, int src_h, int dst_w, int dst_h);

// 7-tap Gaussian, sigma 2, in 1/256 (18 34 49 54 49 34 18). Vertical pass: v = sum g_j r_j (u16, <= 65280);
// horizontal pass: d = (sum_j ((v[x+j] g_j) >> 8) + 128) >> 8. Borders reflect-101 (..., 2, 1 | 0, 1, 2, ...).
inline constexpr int kGauss7[7] = {18, 34, 49, 54, 49, 34, 18};

// The radius-3 Bresenham circle of FAST, clockwise from the top: (dx, dy) of pixel k.
inline constexpr int kFastCircle[16][2] = {{0, -3}, {1, -3}, {2, -2}, {3, -1}, {3, 0},  {3, 1},   {2, 2},   {1, 3},
                                           {0, 3},  {-1, 3}, {-2, 2}, {-3, 1}, {-3, 0}, {-3, -1}, {-2, -2}, {-1, -3}};

struct BriefJob {
  std::int32_t x, y;  // keypoint in level pixels
  std::int32_t c, s;  // round(2^14 cos angle), round(2^14 sin angle)
};

// --- Signatures -------------------------------------------------------------------------------------------------
// h[x] for x in [0, dst_w) of one source row.
using ResizeHRowFn = void (*)(const std::uint8_t* src, const ResizePlan& plan, std::int16_t* h);
// d[x] for x in [0, n) from the two horizontal rows of y0 and y1, wy in [0, 63].
using ResizeVRowFn = void (*)(const std::int16_t* h0, const std::int16_t* h1, int wy, int n, std::uint8_t* dst);
// FAST-9 score of every pixel of [x_begin, x_end) on the row at `row` (reads rows -3..+3, columns -3..+3):
//   s = max(sat(max_a min_{k in arc a} I_k - p), sat(p - min_a max_{k in arc a} I_k))
// over the 16 arcs of 9 contiguous pixels of the radius-3 Bresenham circle; p is a FAST-9 corner at threshold t
// iff s > t. out[x] = s > floor ? s : 0 (scores at or below the lowest threshold in use carry no information). The
// NEON path uses the floor to skip blocks whose upper bound is below it; the AVX2 path does not skip, because on
// x86 the mispredicted early exits cost more than the arc networks they saved.
using Fast9ScoreRowFn = void (*)(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, int floor,
                                 std::uint8_t* out);
// out[x] = max over `rows` rows starting at `first` of first[r stride + x], x in [x_begin, x_end).
using ColumnMaxFn = void (*)(const std::uint8_t* first, std::ptrdiff_t stride, int rows, int x_begin, int x_end,
                             std::uint8_t* out);
// row[x] = row[x] > threshold[x] ? row[x] : 0 for x in [x_begin, x_end).
using ThresholdRowFn = void (*)(std::uint8_t* row, const std::uint8_t* threshold, int x_begin, int x_end);
// Writes, in increasing order, every x in [x_begin, x_end) whose row[x] is strictly greater than its 8 neighbours
// (reads rows -1..+1, columns -1..+1); returns how many. xs needs room for (x_end - x_begin + 1) / 2 + 8 entries
// (strict maxima are never adjacent; SIMD paths store 8 entries at a time).
using Nms3x3RowFn = int (*)(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, std::uint16_t* xs);
// One output row of the 7x7 Gaussian: rows[0..6] are the source rows y-3..y+3 (reflected by the caller), width >= 4;
// tmp holds width + 6 u16 (a 3-element reflected margin on each side).
using Gauss7RowFn = void (*)(const std::uint8_t* const rows[7], int width, std::uint16_t* tmp, std::uint8_t* dst);
// Intensity moments over the circular 31 px patch (kPatchUmax31) around xy[2i], xy[2i+1]:
//   m[2i] = sum u I(x + u, y + v),  m[2i+1] = sum v I(x + u, y + v).
// Reads columns x-15..x+16 and rows y-15..y+15.
using MomentsFn = void (*)(const std::uint8_t* image, std::ptrdiff_t stride, const std::int32_t* xy, int n,
                           std::int32_t* m);
// 32-byte rBRIEF descriptors: bit i of job j is I(p1) < I(p2) for test i of kBriefPattern31 rotated as RotateDx/Dy.
// Reads within radius 19 of each keypoint.
using BriefFn = void (*)(const std::uint8_t* image, std::ptrdiff_t stride, const BriefJob* jobs, int n,
                         std::uint8_t* descriptors);

struct OrbKernels {
  Isa isa = Isa::kScalar;
  ResizeHRowFn resize_h_row = nullptr;
  ResizeVRowFn resize_v_row = nullptr;
  Fast9ScoreRowFn fast9_score_row = nullptr;
  ColumnMaxFn column_max = nullptr;
  ThresholdRowFn threshold_row = nullptr;
  Nms3x3RowFn nms3x3_row = nullptr;
  Gauss7RowFn gauss7_row = nullptr;
  MomentsFn moments = nullptr;
  BriefFn brief = nullptr;
};

// The kernels of `isa`, which must be supported by this CPU and compiled into this build (aborts otherwise).
OrbKernels SelectOrbKernels(Isa isa);

// --- Implementations, named type_operation__isa ---------------------------------------------------------------
#define ATTSLAM_ORB_DECLARE_KERNELS(isa)                                                                               \
  void u8_resize_h_row__##isa(const std::uint8_t* src, const ResizePlan& plan, std::int16_t* h);                       \
  void s16_resize_v_row__##isa(const std::int16_t* h0, const std::int16_t* h1, int wy, int n, std::uint8_t* dst);      \
  void u8_fast9_score_row__##isa(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, int floor,    \
                                 std::uint8_t* out);                                                                   \
  void u8_column_max__##isa(const std::uint8_t* first, std::ptrdiff_t stride, int rows, int x_begin, int x_end,        \
                            std::uint8_t* out);                                                                        \
  void u8_threshold_row__##isa(std::uint8_t* row, const std::uint8_t* threshold, int x_begin, int x_end);              \
  int u8_nms3x3_row__##isa(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, std::uint16_t* xs); \
  void u8_gauss7_row__##isa(const std::uint8_t* const rows[7], int width, std::uint16_t* tmp, std::uint8_t* dst);      \
  void u8_moments31__##isa(const std::uint8_t* image, std::ptrdiff_t stride, const std::int32_t* xy, int n,            \
                           std::int32_t* m);                                                                           \
  void u8_brief256__##isa(const std::uint8_t* image, std::ptrdiff_t stride, const BriefJob* jobs, int n,               \
                          std::uint8_t* descriptors);

ATTSLAM_ORB_DECLARE_KERNELS(scalar)
#if defined(__x86_64__)
ATTSLAM_ORB_DECLARE_KERNELS(avx2)
#endif
#if defined(__aarch64__)
ATTSLAM_ORB_DECLARE_KERNELS(neon)
#endif
#undef ATTSLAM_ORB_DECLARE_KERNELS

}  // namespace attslam::kernels::orb
