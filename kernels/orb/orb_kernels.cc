// Shared, ISA-independent parts of the kernel layer: resampling plans and the dispatch table.
#include <algorithm>
#include <cmath>

#include "kernels/orb/orb_kernels.h"

namespace attslam::kernels::orb {
namespace {

// Left tap and Q6 weight of the right tap for destination index i, pixel-centre convention.
void SourceTap(int i, double ratio, int src_n, int* left, int* weight) {
  const double f = std::clamp((i + 0.5) * ratio - 0.5, 0.0, static_cast<double>(src_n - 1));
  int i0 = static_cast<int>(std::floor(f));
  int w = static_cast<int>(std::lround((f - i0) * 64.0));
  if (w == 64) {
    ++i0;
    w = 0;
  }
  *left = i0;
  *weight = w;
}

}  // namespace

ResizePlan BuildResizePlan(int src_w, int src_h, int dst_w, int dst_h) {
  ATTSLAM_CHECK(src_w >= 2 && src_h >= 2 && dst_w >= 1 && dst_h >= 1);
  ResizePlan p;
  p.src_w = src_w;
  p.src_h = src_h;
  p.dst_w = dst_w;
  p.dst_h = dst_h;
  p.x0.resize(static_cast<std::size_t>(dst_w));
  p.wx.resize(static_cast<std::size_t>(dst_w));
  const double rx = static_cast<double>(src_w) / dst_w;
  for (int x = 0; x < dst_w; ++x) {
    int x0 = 0, w = 0;
    SourceTap(x, rx, src_w, &x0, &w);
    if (x0 > src_w - 2) {  // the last column: the right tap alone
      x0 = src_w - 2;
      w = 64;
    }
    p.x0[static_cast<std::size_t>(x)] = x0;
    p.wx[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(w);
  }
  p.y0.resize(static_cast<std::size_t>(dst_h));
  p.y1.resize(static_cast<std::size_t>(dst_h));
  p.wy.resize(static_cast<std::size_t>(dst_h));
  const double ry = static_cast<double>(src_h) / dst_h;
  for (int y = 0; y < dst_h; ++y) {
    int y0 = 0, w = 0;
    SourceTap(y, ry, src_h, &y0, &w);
    y0 = std::min(y0, src_h - 1);
    p.y0[static_cast<std::size_t>(y)] = y0;
    p.y1[static_cast<std::size_t>(y)] = std::min(y0 + 1, src_h - 1);
    p.wy[static_cast<std::size_t>(y)] = static_cast<std::int16_t>(w);
  }
  p.groups.resize(static_cast<std::size_t>(dst_w / 8));
  for (std::size_t g = 0; g < p.groups.size(); ++g) {
    ResizeGroup& group = p.groups[g];
    const int first = p.x0[8 * g], last = p.x0[8 * g + 7] + 1;
    int start = std::min(first, src_w - 16);
    if (src_w < 16 || last - start > 15) continue;  // start stays -1: computed with the formula
    group.start = start;
    for (int k = 0; k < 8; ++k) {
      const int a = p.x0[8 * g + static_cast<std::size_t>(k)] - start;
      const int w = p.wx[8 * g + static_cast<std::size_t>(k)];
      group.index[2 * k] = static_cast<std::uint8_t>(a);
      group.index[2 * k + 1] = static_cast<std::uint8_t>(a + 1);
      group.weight[2 * k] = static_cast<std::int8_t>(64 - w);
      group.weight[2 * k + 1] = static_cast<std::int8_t>(w);
    }
  }
  return p;
}

OrbKernels SelectOrbKernels(Isa isa) {
  ATTSLAM_CHECK(IsaSupported(isa));
#define ATTSLAM_ORB_TABLE(tag, isa_value)                                                                            \
  OrbKernels {                                                                                                       \
    isa_value, &u8_resize_h_row__##tag, &s16_resize_v_row__##tag, &u8_fast9_score_row__##tag, &u8_column_max__##tag, \
        &u8_threshold_row__##tag, &u8_nms3x3_row__##tag, &u8_gauss7_row__##tag, &u8_moments31__##tag,                \
        &u8_brief256__##tag                                                                                          \
  }
  switch (isa) {
    case Isa::kScalar:
      return ATTSLAM_ORB_TABLE(scalar, Isa::kScalar);
#if defined(__x86_64__)
    case Isa::kAvx2:
      return ATTSLAM_ORB_TABLE(avx2, Isa::kAvx2);
#endif
#if defined(__aarch64__)
    case Isa::kNeon:
      return ATTSLAM_ORB_TABLE(neon, Isa::kNeon);
#endif
    default:
      break;
  }
#undef ATTSLAM_ORB_TABLE
  ATTSLAM_CHECK(false && "ISA supported by the CPU but not compiled into this build");
  return {};
}

}  // namespace attslam::kernels::orb
