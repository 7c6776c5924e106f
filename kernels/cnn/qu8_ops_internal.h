// Shared, internal-linkage pieces of the non-conv int8 ops (each TU gets its own copy, compiled with its own flags).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/cnn/qu8_conv.h"

namespace attslam::kernels::cnn {
namespace {

// The similarity lambda of qu8_conv.h around the integer dot products of one variant:
//   energy(p) = sum_ch p[ch]^2,   cross(p, q, &pq, &qq) sets pq = sum p q and qq = sum q^2   (exact integers)
//   m(y, x)   = max over the (2d+1)^2 neighbours (y', x') in the image with qq > 0 of  pq / sqrt(pp qq)
//   lambda    = clamp(sum_{pp > 0} pp min(m, 1) / sum_{pp > 0} pp, 0, 1)   (double, in this order)
// Every variant, scalar included, runs this one function, so the float part is the same sequence of IEEE
// operations everywhere (the files are compiled with -ffp-contract=off); only the integer dots differ.
template <class Energy, class Cross>
float SimilarityLambda(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c, int d, Energy energy,
                       Cross cross) {
  ATTSLAM_CHECK(c >= 0 && c <= 32768 && d >= 0);
  auto px = [&](const std::uint8_t* t, int y, int x) { return t + (static_cast<std::size_t>(y) * w + x) * c; };
  double num = 0.0, den = 0.0;
  std::int64_t energy_b = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      energy_b += energy(px(b, y, x));
      const std::int64_t ea = energy(px(a, y, x));
      if (ea == 0) continue;
      double m = 0.0;
      for (int dy = -d; dy <= d; ++dy) {
        for (int dx = -d; dx <= d; ++dx) {
          const int by = y + dy, bx = x + dx;
          if (by < 0 || by >= h || bx < 0 || bx >= w) continue;
          std::int64_t ab = 0, eb = 0;
          cross(px(a, y, x), px(b, by, bx), &ab, &eb);
          if (eb == 0) continue;
          m = std::max(m, static_cast<double>(ab) / std::sqrt(static_cast<double>(ea) * static_cast<double>(eb)));
        }
      }
      num += static_cast<double>(ea) * std::min(m, 1.0);
      den += static_cast<double>(ea);
    }
  }
  if (den <= 0.0) return energy_b == 0 ? 1.0f : 0.0f;
  return static_cast<float>(std::clamp(num / den, 0.0, 1.0));
}

// The EMA + requantisation of one channel, as qs32_ema_relu_qu8__scalar computes it: the SIMD files use it for
// channel tails, so tails and vector lanes follow the same IEEE operation sequence.
inline std::uint8_t EmaReluOne(std::int32_t acc, float acc_scale, float beta, float one_minus_beta, float inv_out_scale,
                               float* state) {
  const float xv = static_cast<float>(acc) * acc_scale;
  const float s = beta * xv + one_minus_beta * *state;
  *state = s;
  return static_cast<std::uint8_t>(std::clamp(std::nearbyint(s * inv_out_scale), 0.0f, 255.0f));
}

}  // namespace
}  // namespace attslam::kernels::cnn
