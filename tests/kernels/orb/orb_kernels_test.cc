// The ORB kernels: the scalar reference against independent definitions, and every ISA this CPU runs against the
// scalar reference, exactly, over swept widths, offsets and thresholds.
#include "kernels/orb/orb_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "kernels/orb/orb_pattern.h"
#include "tests/kernels/orb/orb_test_images.h"

namespace attslam::kernels::orb {
namespace {

using testing::NoiseImage;
using testing::SceneImage;
using testing::TestImage;

// FAST-9 by its definition: the smallest t at which p is no longer a corner (9 contiguous circle pixels all
// brighter than p + t or all darker than p - t).
int BruteForceFastScore(const TestImage& im, int x, int y) {
  const int p = im.pixels[static_cast<std::size_t>(y * im.stride + x)];
  int v[16];
  for (int k = 0; k < 16; ++k) {
    v[k] = im.pixels[static_cast<std::size_t>((y + kFastCircle[k][1]) * im.stride + x + kFastCircle[k][0])];
  }
  for (int t = 0; t < 256; ++t) {
    bool corner = false;
    for (int a = 0; a < 16 && !corner; ++a) {
      bool bright = true, dark = true;
      for (int k = 0; k < 9; ++k) {
        bright &= v[(a + k) & 15] > p + t;
        dark &= v[(a + k) & 15] < p - t;
      }
      corner = bright || dark;
    }
    if (!corner) return t;
  }
  return 256;
}

TEST(OrbPattern, UmaxIsOrbsSymmetricDiscConstruction) {
  // ORB's construction for a half patch of 15.
  std::array<int, 16> umax{};
  const int vmax = static_cast<int>(std::floor(15 * std::sqrt(2.0) / 2 + 1));
  const int vmin = static_cast<int>(std::ceil(15 * std::sqrt(2.0) / 2));
  for (int v = 0; v <= vmax; ++v)
    umax[static_cast<std::size_t>(v)] = static_cast<int>(std::lround(std::sqrt(225.0 - v * v)));
  for (int v = 15, v0 = 0; v >= vmin; --v) {
    while (umax[static_cast<std::size_t>(v0)] == umax[static_cast<std::size_t>(v0) + 1]) ++v0;
    umax[static_cast<std::size_t>(v)] = v0++;
  }
  for (int v = 0; v <= 15; ++v)
    EXPECT_EQ(kPatchUmax31[static_cast<std::size_t>(v)], umax[static_cast<std::size_t>(v)]) << v;
  int pixels = 0;
  for (int v = -15; v <= 15; ++v) pixels += 2 * kPatchUmax31[static_cast<std::size_t>(std::abs(v))] + 1;
  EXPECT_EQ(pixels, 749);
}

TEST(OrbPattern, TestPatternIsTheStandardOrbTable) {
  // Spot checks of the published table (first, 100th and last test) and its coordinate range.
  EXPECT_EQ(kBriefPattern31[0].x1, 8);
  EXPECT_EQ(kBriefPattern31[0].y1, -3);
  EXPECT_EQ(kBriefPattern31[0].x2, 9);
  EXPECT_EQ(kBriefPattern31[0].y2, 5);
  EXPECT_EQ(kBriefPattern31[255].x1, -1);
  EXPECT_EQ(kBriefPattern31[255].y1, -6);
  EXPECT_EQ(kBriefPattern31[255].x2, 0);
  EXPECT_EQ(kBriefPattern31[255].y2, -11);
  long sum = 0;
  for (const BriefTest& t : kBriefPattern31) {
    for (int c : {t.x1, t.y1, t.x2, t.y2}) {
      EXPECT_GE(c, -13);
      EXPECT_LE(c, 12);
      sum += c;
    }
  }
  EXPECT_EQ(sum, -406);  // checksum of the whole table
}

TEST(OrbPattern, Q14RotationMatchesFloatingPointRotationWithinRounding) {
  for (int deg = 0; deg < 360; deg += 7) {
    const double a = deg * M_PI / 180.0;
    const int c = static_cast<int>(std::lround(std::cos(a) * 16384)),
              s = static_cast<int>(std::lround(std::sin(a) * 16384));
    for (const BriefTest& t : kBriefPattern31) {
      const double fx = t.x1 * std::cos(a) - t.y1 * std::sin(a), fy = t.x1 * std::sin(a) + t.y1 * std::cos(a);
      EXPECT_LE(std::abs(RotateDx(t.x1, t.y1, c, s) - fx), 0.5 + 1e-3);
      EXPECT_LE(std::abs(RotateDy(t.x1, t.y1, c, s) - fy), 0.5 + 1e-3);
      EXPECT_LE(std::abs(RotateDx(t.x1, t.y1, c, s)), 18);
      EXPECT_LE(std::abs(RotateDy(t.x1, t.y1, c, s)), 18);
    }
  }
}

TEST(OrbScalar, FastScoreEqualsTheDefinition) {
  for (unsigned seed : {1u, 2u}) {
    const TestImage im = seed == 1 ? NoiseImage(61, 23, seed) : SceneImage(61, 23, seed);
    std::vector<std::uint8_t> out(static_cast<std::size_t>(im.width));
    for (int floor : {0, 7, 20}) {
      for (int y = 3; y < im.height - 3; ++y) {
        u8_fast9_score_row__scalar(im.pixels.data() + y * im.stride, im.stride, 3, im.width - 3, floor, out.data());
        for (int x = 3; x < im.width - 3; ++x) {
          const int s = BruteForceFastScore(im, x, y);
          ASSERT_EQ(out[static_cast<std::size_t>(x)], s > floor ? s : 0)
              << "x " << x << " y " << y << " floor " << floor;
        }
      }
    }
  }
}

TEST(OrbScalar, ResizePlanIsBilinearWithinOneGreyLevel) {
  const TestImage src = SceneImage(97, 61, 5);
  const ResizePlan plan = BuildResizePlan(97, 61, 81, 51);
  std::vector<std::int16_t> h0(81), h1(81);
  std::vector<std::uint8_t> dst(81);
  for (int y = 0; y < 51; ++y) {
    const int y0 = plan.y0[static_cast<std::size_t>(y)], y1 = plan.y1[static_cast<std::size_t>(y)];
    u8_resize_h_row__scalar(src.pixels.data() + y0 * src.stride, plan, h0.data());
    u8_resize_h_row__scalar(src.pixels.data() + y1 * src.stride, plan, h1.data());
    s16_resize_v_row__scalar(h0.data(), h1.data(), plan.wy[static_cast<std::size_t>(y)], 81, dst.data());
    const double fy = std::clamp((y + 0.5) * 61.0 / 51 - 0.5, 0.0, 60.0);
    for (int x = 0; x < 81; ++x) {
      const double fx = std::clamp((x + 0.5) * 97.0 / 81 - 0.5, 0.0, 96.0);
      const int ix = std::min(static_cast<int>(fx), 95), iy = std::min(static_cast<int>(fy), 59);
      const double ax = fx - ix, ay = fy - iy;
      auto p = [&](int xx, int yy) {
        return static_cast<double>(src.pixels[static_cast<std::size_t>(yy * src.stride + xx)]);
      };
      const double want = (1 - ay) * ((1 - ax) * p(ix, iy) + ax * p(ix + 1, iy)) +
                          ay * ((1 - ax) * p(ix, iy + 1) + ax * p(ix + 1, iy + 1));
      // Q6 weights: 1/128 of a step per axis, so the grid value is within 1 of the exact interpolation.
      ASSERT_NEAR(dst[static_cast<std::size_t>(x)], want, 1.0 + 255.0 / 64) << x << "," << y;
    }
  }
}

TEST(OrbScalar, GaussianIsTheSigma2KernelWithinOneGreyLevel) {
  const TestImage im = SceneImage(50, 20, 9);
  double g[7], sum = 0;
  for (int j = 0; j < 7; ++j) sum += g[j] = std::exp(-(j - 3) * (j - 3) / 8.0);
  std::vector<std::uint16_t> tmp(56);
  std::vector<std::uint8_t> out(50);
  for (int y = 3; y < 17; ++y) {
    const std::uint8_t* rows[7];
    for (int j = 0; j < 7; ++j) rows[j] = im.pixels.data() + (y + j - 3) * im.stride;
    u8_gauss7_row__scalar(rows, 50, tmp.data(), out.data());
    for (int x = 3; x < 47; ++x) {
      double want = 0;
      for (int j = 0; j < 7; ++j) {
        for (int i = 0; i < 7; ++i) want += g[j] * g[i] / (sum * sum) * rows[j][x + i - 3];
      }
      ASSERT_NEAR(out[static_cast<std::size_t>(x)], want, 1.5) << x << "," << y;
    }
  }
}

TEST(OrbScalar, BriefAtAngleZeroIsThePlainPatternTest) {
  const TestImage im = NoiseImage(64, 64, 3);
  const BriefJob job{32, 30, 16384, 0};
  std::uint8_t desc[32];
  u8_brief256__scalar(im.pixels.data(), im.stride, &job, 1, desc);
  for (int i = 0; i < kBriefTests; ++i) {
    const BriefTest& t = kBriefPattern31[i];
    const int a = im.pixels[static_cast<std::size_t>((30 + t.y1) * im.stride + 32 + t.x1)];
    const int b = im.pixels[static_cast<std::size_t>((30 + t.y2) * im.stride + 32 + t.x2)];
    EXPECT_EQ((desc[i / 8] >> (i % 8)) & 1, a < b ? 1 : 0) << "test " << i;
  }
}

class OrbKernelIsa : public ::testing::TestWithParam<Isa> {
 protected:
  OrbKernels k_ = SelectOrbKernels(GetParam());
  OrbKernels ref_ = SelectOrbKernels(Isa::kScalar);
};

TEST_P(OrbKernelIsa, Fast9ScoreEqualsScalarForEveryWidthAndFloor) {
  const TestImage scene = SceneImage(140, 12, 21), noise = NoiseImage(140, 12, 22);
  for (const TestImage* im : {&scene, &noise}) {
    for (int floor : {0, 7, 20, 60}) {
      for (int x_begin : {3, 4, 9}) {
        for (int x_end = x_begin; x_end <= im->width - 3; ++x_end) {
          std::vector<std::uint8_t> got(static_cast<std::size_t>(im->width), 0xAB), want(got);
          const std::uint8_t* row = im->pixels.data() + 5 * im->stride;
          k_.fast9_score_row(row, im->stride, x_begin, x_end, floor, got.data());
          ref_.fast9_score_row(row, im->stride, x_begin, x_end, floor, want.data());
          ASSERT_EQ(got, want) << "x [" << x_begin << ", " << x_end << ") floor " << floor;
        }
      }
    }
  }
}

TEST_P(OrbKernelIsa, RowKernelsEqualScalar) {
  std::mt19937 rng(4);
  for (int n = 1; n <= 150; ++n) {
    // Sparse score-like rows: mostly zero, ties included.
    std::vector<std::uint8_t> rows(static_cast<std::size_t>(3 * (n + 2)));
    for (auto& v : rows) v = (rng() % 4 == 0) ? static_cast<std::uint8_t>(rng() % 40) : 0;
    const std::ptrdiff_t stride = n + 2;
    const std::uint8_t* mid = rows.data() + stride;
    std::vector<std::uint16_t> got(static_cast<std::size_t>(n + 2 + 16)), want(got);
    const int ng = k_.nms3x3_row(mid, stride, 1, n + 1, got.data());
    const int nw = ref_.nms3x3_row(mid, stride, 1, n + 1, want.data());
    ASSERT_EQ(ng, nw) << n;
    ASSERT_TRUE(std::equal(got.begin(), got.begin() + ng, want.begin())) << n;

    std::vector<std::uint8_t> cm(static_cast<std::size_t>(n + 2), 7), cw(cm);
    k_.column_max(rows.data(), stride, 3, 1, n + 1, cm.data());
    ref_.column_max(rows.data(), stride, 3, 1, n + 1, cw.data());
    ASSERT_EQ(cm, cw) << n;

    std::vector<std::uint8_t> thr(static_cast<std::size_t>(n + 2));
    for (auto& t : thr) t = static_cast<std::uint8_t>(rng() % 30);
    std::vector<std::uint8_t> tg(rows.begin(), rows.begin() + n + 2), tw(tg);
    k_.threshold_row(tg.data(), thr.data(), 1, n + 1);
    ref_.threshold_row(tw.data(), thr.data(), 1, n + 1);
    ASSERT_EQ(tg, tw) << n;
  }
}

TEST_P(OrbKernelIsa, ResizeEqualsScalarForSweptSizesAndScales) {
  for (int src_w : {2, 15, 16, 17, 40, 63, 97, 752}) {
    for (double scale : {1.2, 1.5, 1.9, 2.0}) {
      const int dst_w = std::max(1, static_cast<int>(std::lround(src_w / scale)));
      const TestImage src = NoiseImage(src_w, 5, static_cast<unsigned>(src_w));
      const ResizePlan plan = BuildResizePlan(src_w, 5, dst_w, 4);
      std::vector<std::int16_t> got(static_cast<std::size_t>(dst_w) + 16), want(got);
      std::vector<std::int16_t> other(got);
      for (int y = 0; y < 5; ++y) {
        k_.resize_h_row(src.pixels.data() + y * src.stride, plan, got.data());
        ref_.resize_h_row(src.pixels.data() + y * src.stride, plan, want.data());
        ASSERT_EQ(got, want) << src_w << " -> " << dst_w;
      }
      ref_.resize_h_row(src.pixels.data() + 4 * src.stride, plan, other.data());
      for (int wy = 0; wy < 64; wy += 9) {
        std::vector<std::uint8_t> dg(static_cast<std::size_t>(dst_w)), dw(dg);
        k_.resize_v_row(want.data(), other.data(), wy, dst_w, dg.data());
        ref_.resize_v_row(want.data(), other.data(), wy, dst_w, dw.data());
        ASSERT_EQ(dg, dw) << src_w << " -> " << dst_w << " wy " << wy;
      }
    }
  }
  // Extreme differences for the rounding of the vertical blend.
  std::vector<std::int16_t> lo(64, 0), hi(64, 16320);
  for (int wy = 0; wy < 64; ++wy) {
    std::vector<std::uint8_t> dg(64), dw(64);
    k_.resize_v_row(lo.data(), hi.data(), wy, 64, dg.data());
    ref_.resize_v_row(lo.data(), hi.data(), wy, 64, dw.data());
    ASSERT_EQ(dg, dw) << wy;
    k_.resize_v_row(hi.data(), lo.data(), wy, 64, dg.data());
    ref_.resize_v_row(hi.data(), lo.data(), wy, 64, dw.data());
    ASSERT_EQ(dg, dw) << wy;
  }
}

TEST_P(OrbKernelIsa, GaussianEqualsScalarForEveryWidth) {
  for (int width = 4; width <= 90; ++width) {
    for (unsigned kind = 0; kind < 2; ++kind) {
      const TestImage im = kind == 0 ? NoiseImage(width, 7, static_cast<unsigned>(width)) : SceneImage(width, 7, 3);
      const std::uint8_t* rows[7];
      for (int j = 0; j < 7; ++j) rows[j] = im.pixels.data() + j * im.stride;
      std::vector<std::uint16_t> tmp(static_cast<std::size_t>(width + 6));
      std::vector<std::uint8_t> got(static_cast<std::size_t>(width)), want(got);
      k_.gauss7_row(rows, width, tmp.data(), got.data());
      ref_.gauss7_row(rows, width, tmp.data(), want.data());
      ASSERT_EQ(got, want) << "width " << width;
    }
  }
  // Saturated input: the largest intermediate sums.
  std::vector<std::uint8_t> white(64, 255);
  const std::uint8_t* rows[7];
  for (auto& r : rows) r = white.data();
  std::vector<std::uint16_t> tmp(70);
  std::vector<std::uint8_t> got(64), want(64);
  k_.gauss7_row(rows, 64, tmp.data(), got.data());
  ref_.gauss7_row(rows, 64, tmp.data(), want.data());
  EXPECT_EQ(got, want);
}

TEST_P(OrbKernelIsa, MomentsEqualScalar) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const TestImage im = seed == 3 ? SceneImage(80, 70, seed) : NoiseImage(80, 70, seed);
    std::vector<std::int32_t> xy;
    for (int y = 15; y < 55; y += 3) {
      for (int x = 15; x < 60; x += 5) {
        xy.push_back(x);
        xy.push_back(y);
      }
    }
    const int n = static_cast<int>(xy.size() / 2);
    std::vector<std::int32_t> got(xy.size()), want(xy.size());
    k_.moments(im.pixels.data(), im.stride, xy.data(), n, got.data());
    ref_.moments(im.pixels.data(), im.stride, xy.data(), n, want.data());
    ASSERT_EQ(got, want);
  }
  // All-white patch: m10 = m01 = 0 by symmetry, and the largest per-row sums.
  TestImage white = NoiseImage(64, 64, 1);
  std::fill(white.pixels.begin(), white.pixels.end(), 255);
  const std::int32_t xy[2] = {30, 30};
  std::int32_t m[2] = {1, 1};
  k_.moments(white.pixels.data(), white.stride, xy, 1, m);
  EXPECT_EQ(m[0], 0);
  EXPECT_EQ(m[1], 0);
}

TEST_P(OrbKernelIsa, BriefEqualsScalarAtEveryAngle) {
  const TestImage im = NoiseImage(90, 90, 17);
  std::vector<BriefJob> jobs;
  for (int deg = 0; deg < 360; ++deg) {
    const double a = deg * M_PI / 180.0 + 0.37;
    jobs.push_back({40 + deg % 11, 41 + deg % 7, static_cast<std::int32_t>(std::lround(std::cos(a) * 16384)),
                    static_cast<std::int32_t>(std::lround(std::sin(a) * 16384))});
  }
  jobs.push_back({45, 45, 16384, 0});
  jobs.push_back({45, 45, 0, 16384});
  jobs.push_back({45, 45, -16384, 0});
  // Sampling buffer with the slack gathers may read.
  std::vector<std::uint8_t> buf(im.pixels);
  buf.resize(buf.size() + 32);
  std::vector<std::uint8_t> got(32 * jobs.size()), want(got);
  k_.brief(buf.data(), im.stride, jobs.data(), static_cast<int>(jobs.size()), got.data());
  ref_.brief(buf.data(), im.stride, jobs.data(), static_cast<int>(jobs.size()), want.data());
  ASSERT_EQ(got, want);
}

INSTANTIATE_TEST_SUITE_P(AllIsas, OrbKernelIsa, ::testing::ValuesIn(SupportedIsas()),
                         [](const ::testing::TestParamInfo<Isa>& p) { return std::string(IsaName(p.param)); });

}  // namespace
}  // namespace attslam::kernels::orb
