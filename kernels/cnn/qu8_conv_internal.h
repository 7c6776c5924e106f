// Shared, internal-linkage helpers of the per-ISA int8 conv files (each TU gets its own copy, compiled with its
// own flags, so nothing built with wider ISA flags leaks into another path through the linker).
#pragma once

#include <cstdint>
#include <cstring>

#include "kernels/cnn/qu8_conv.h"

namespace attslam::kernels::cnn {
namespace {

// Writes output pixels [x, x + np) of row y, channels [co0, co0 + nr) clipped to cout, from acc[p][nr].
inline void StoreTile(const QConvArgs& a, const PackedConv& w, int y, int x, int np, int co0, const std::int32_t* acc) {
  const int n = w.cout - co0 < w.nr ? w.cout - co0 : w.nr;
  for (int p = 0; p < np; ++p) {
    const std::size_t o = y * a.out_row_stride + (x + p) * a.out_pixel_stride + co0;
    const std::int32_t* ap = acc + p * w.nr;
    if (a.out_u8 != nullptr) {
      for (int j = 0; j < n; ++j) a.out_u8[o + j] = RequantizeRelu(ap[j], w.requant[co0 + j]);
    } else {
      for (int j = 0; j < n; ++j) a.out_i32[o + j] = ap[j];
    }
  }
}

// The output walk every SIMD conv shares: per row, pairs of nr-channel blocks in tiles of 4 pixels then the
// pixel tail, then the last single block the same way. Tile<NP, NB>(a, w, y, x, b) computes NP pixels from x and
// NB blocks from b; passed as template arguments so the calls stay direct and inline.
using TileFn = void (*)(const QConvArgs& a, const PackedConv& w, int y, int x, int b);
template <TileFn kTile4x2, TileFn kTile1x2, TileFn kTile4x1, TileFn kTile1x1>
inline void ForEachTile(const QConvArgs& a, const PackedConv& w) {
  const int blocks = w.cout_pad / w.nr;
  for (int y = 0; y < a.out_h; ++y) {
    int b = 0;
    for (; b + 2 <= blocks; b += 2) {
      int x = 0;
      for (; x + 4 <= a.out_w; x += 4) kTile4x2(a, w, y, x, b);
      for (; x < a.out_w; ++x) kTile1x2(a, w, y, x, b);
    }
    for (; b < blocks; ++b) {
      int x = 0;
      for (; x + 4 <= a.out_w; x += 4) kTile4x1(a, w, y, x, b);
      for (; x < a.out_w; ++x) kTile1x1(a, w, y, x, b);
    }
  }
}

inline std::uint32_t Load4(const std::uint8_t* p) {
  std::uint32_t u;
  std::memcpy(&u, p, 4);
  return u;
}

}  // namespace
}  // namespace attslam::kernels::cnn
