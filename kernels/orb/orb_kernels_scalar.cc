// Scalar reference of the ORB kernels: the formulas of orb_kernels.h written out directly. The SIMD variants must
// return exactly these values.
#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "kernels/orb/orb_kernels.h"
#include "kernels/orb/orb_pattern.h"

namespace attslam::kernels::orb {

void u8_resize_h_row__scalar(const std::uint8_t* src, const ResizePlan& plan, std::int16_t* h) {
  for (int x = 0; x < plan.dst_w; ++x) {
    const int x0 = plan.x0[x], w = plan.wx[x];
    h[x] = static_cast<std::int16_t>(src[x0] * (64 - w) + src[x0 + 1] * w);
  }
}

void s16_resize_v_row__scalar(const std::int16_t* h0, const std::int16_t* h1, int wy, int n, std::uint8_t* dst) {
  const int c = wy << 9;
  for (int x = 0; x < n; ++x) {
    const int d = h1[x] - h0[x];
    const int t = h0[x] + ((((d * c) >> 14) + 1) >> 1);
    dst[x] = static_cast<std::uint8_t>((t + 32) >> 6);
  }
}

void u8_fast9_score_row__scalar(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, int floor,
                                std::uint8_t* out) {
  std::ptrdiff_t offset[16];
  for (int k = 0; k < 16; ++k) offset[k] = kFastCircle[k][1] * stride + kFastCircle[k][0];
  for (int x = x_begin; x < x_end; ++x) {
    const std::uint8_t* c = row + x;
    const int p = c[0];
    int v[16];
    for (int k = 0; k < 16; ++k) v[k] = c[offset[k]];
    // Every arc of 9 contains k or k + 8 for each k, so this pair bound caps the score and rejects most pixels.
    int ub_bright = 255, ub_dark = 0;
    for (int k = 0; k < 8; ++k) {
      ub_bright = std::min(ub_bright, std::max(v[k], v[k + 8]));
      ub_dark = std::max(ub_dark, std::min(v[k], v[k + 8]));
    }
    if (std::max(ub_bright - p, p - ub_dark) <= floor) {
      out[x] = 0;
      continue;
    }
    // Arc extrema by doubling (the same network as the SIMD paths; tests check it against the definition):
    // max(min(I_a..I_a+8), min(I_a+1..I_a+9)) = min(min(I_a+1..I_a+8), max(I_a, I_a+9)) for even a, and the
    // 8-minima at odd starts come from 2- and 4-minima at odd starts. Dark: min and max exchanged.
    int mn2[8], mx2[8], mn4[8], mx4[8];
    for (int j = 0; j < 8; ++j) {
      mn2[j] = std::min(v[2 * j + 1], v[(2 * j + 2) & 15]);
      mx2[j] = std::max(v[2 * j + 1], v[(2 * j + 2) & 15]);
    }
    for (int j = 0; j < 8; ++j) {
      mn4[j] = std::min(mn2[j], mn2[(j + 1) & 7]);
      mx4[j] = std::max(mx2[j], mx2[(j + 1) & 7]);
    }
    int bright = 0, dark = 255;
    for (int j = 0; j < 8; ++j) {
      const int mn8 = std::min(mn4[j], mn4[(j + 2) & 7]), mx8 = std::max(mx4[j], mx4[(j + 2) & 7]);
      bright = std::max(bright, std::min(mn8, std::max(v[2 * j], v[(2 * j + 9) & 15])));
      dark = std::min(dark, std::max(mx8, std::min(v[2 * j], v[(2 * j + 9) & 15])));
    }
    const int s = std::max({bright - p, p - dark, 0});
    out[x] = static_cast<std::uint8_t>(s > floor ? s : 0);
  }
}

void u8_column_max__scalar(const std::uint8_t* first, std::ptrdiff_t stride, int rows, int x_begin, int x_end,
                           std::uint8_t* out) {
  for (int x = x_begin; x < x_end; ++x) {
    std::uint8_t m = 0;
    for (int r = 0; r < rows; ++r) m = std::max(m, first[r * stride + x]);
    out[x] = m;
  }
}

void u8_threshold_row__scalar(std::uint8_t* row, const std::uint8_t* threshold, int x_begin, int x_end) {
  for (int x = x_begin; x < x_end; ++x) row[x] = row[x] > threshold[x] ? row[x] : 0;
}

int u8_nms3x3_row__scalar(const std::uint8_t* row, std::ptrdiff_t stride, int x_begin, int x_end, std::uint16_t* xs) {
  int n = 0;
  const std::uint8_t* up = row - stride;
  const std::uint8_t* down = row + stride;
  for (int x = x_begin; x < x_end; ++x) {
    const int s = row[x];
    if (s == 0) continue;
    if (s > row[x - 1] && s > row[x + 1] && s > up[x - 1] && s > up[x] && s > up[x + 1] && s > down[x - 1] &&
        s > down[x] && s > down[x + 1]) {
      xs[n++] = static_cast<std::uint16_t>(x);
    }
  }
  return n;
}

void u8_gauss7_row__scalar(const std::uint8_t* const rows[7], int width, std::uint16_t* tmp, std::uint8_t* dst) {
  std::uint16_t* v = tmp + 3;
  for (int x = 0; x < width; ++x) {
    int sum = 0;
    for (int j = 0; j < 7; ++j) sum += kGauss7[j] * rows[j][x];
    v[x] = static_cast<std::uint16_t>(sum);
  }
  for (int j = 1; j <= 3; ++j) {
    v[-j] = v[j];
    v[width - 1 + j] = v[width - 1 - j];
  }
  for (int x = 0; x < width; ++x) {
    int sum = 0;
    for (int j = 0; j < 7; ++j) sum += (v[x + j - 3] * kGauss7[j]) >> 8;
    dst[x] = static_cast<std::uint8_t>((sum + 128) >> 8);
  }
}

void u8_moments31__scalar(const std::uint8_t* image, std::ptrdiff_t stride, const std::int32_t* xy, int n,
                          std::int32_t* m) {
  for (int i = 0; i < n; ++i) {
    const std::uint8_t* center = image + xy[2 * i + 1] * stride + xy[2 * i];
    std::int32_t m10 = 0, m01 = 0;
    for (int v = -kHalfPatch; v <= kHalfPatch; ++v) {
      const int d = kPatchUmax31[static_cast<std::size_t>(std::abs(v))];
      const std::uint8_t* r = center + v * stride;
      for (int u = -d; u <= d; ++u) {
        m10 += u * r[u];
        m01 += v * r[u];
      }
    }
    m[2 * i] = m10;
    m[2 * i + 1] = m01;
  }
}

void u8_brief256__scalar(const std::uint8_t* image, std::ptrdiff_t stride, const BriefJob* jobs, int n,
                         std::uint8_t* descriptors) {
  for (int j = 0; j < n; ++j) {
    const BriefJob& job = jobs[j];
    const std::uint8_t* center = image + job.y * stride + job.x;
    std::uint8_t* desc = descriptors + 32 * j;
    std::memset(desc, 0, 32);
    for (int i = 0; i < kBriefTests; ++i) {
      const BriefTest& t = kBriefPattern31[i];
      const int a = center[RotateDy(t.x1, t.y1, job.c, job.s) * stride + RotateDx(t.x1, t.y1, job.c, job.s)];
      const int b = center[RotateDy(t.x2, t.y2, job.c, job.s) * stride + RotateDx(t.x2, t.y2, job.c, job.s)];
      desc[i >> 3] = static_cast<std::uint8_t>(desc[i >> 3] | ((a < b) << (i & 7)));
    }
  }
}

}  // namespace attslam::kernels::orb
