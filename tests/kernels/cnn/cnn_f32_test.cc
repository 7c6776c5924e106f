// fp32 reference layers against naive, independently written implementations (explicitly padded copies,
// different loop orders), and the correlation / lambda / EMA formulas of cnn_f32.h.
#include "kernels/cnn/cnn_f32.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/kernels/cnn/cnn_test_util.h"

namespace attslam::kernels::cnn {
namespace {

using testing::RandomTensor;

ConvF32 RandomConv(int k, int cin, int cout, unsigned seed) {
  ConvF32 c;
  c.k = k, c.cin = cin, c.cout = cout;
  const TensorF32 w = RandomTensor(1, cout * k * k, cin, seed);
  c.w = w.v;
  c.bias = RandomTensor(1, 1, cout, seed + 1).v;
  return c;
}

// Naive conv: zero-padded copy of the input, then out = b + sum over a flat (ci, ky, kx) loop.
TensorF32 NaiveConv(const TensorF32& in, const ConvF32& c, bool relu) {
  const int p = (c.k - 1) / 2;
  TensorF32 pad;
  pad.Resize(in.h + 2 * p, in.w + 2 * p, in.c);
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x)
      for (int ci = 0; ci < in.c; ++ci) pad.at(y + p, x + p, ci) = in.at(y, x, ci);
  TensorF32 out;
  out.Resize(in.h, in.w, c.cout);
  for (int co = 0; co < c.cout; ++co) {
    for (int y = 0; y < in.h; ++y) {
      for (int x = 0; x < in.w; ++x) {
        double s = c.bias[co];
        for (int ci = 0; ci < c.cin; ++ci)
          for (int ky = 0; ky < c.k; ++ky)
            for (int kx = 0; kx < c.k; ++kx)
              s += static_cast<double>(c.weight(co, ky, kx, ci)) * static_cast<double>(pad.at(y + ky, x + kx, ci));
        out.at(y, x, co) = relu ? static_cast<float>(std::fmax(s, 0.0)) : static_cast<float>(s);
      }
    }
  }
  return out;
}

TEST(CnnF32, ConvMatchesNaiveOnSweptShapes) {
  unsigned seed = 10;
  for (int k : {1, 3}) {
    for (int cin : {1, 3, 8}) {
      for (int cout : {1, 5}) {
        for (auto [h, w] : {std::pair{1, 1}, {3, 5}, {6, 4}}) {
          for (bool relu : {false, true}) {
            const TensorF32 in = RandomTensor(h, w, cin, ++seed);
            const ConvF32 c = RandomConv(k, cin, cout, ++seed);
            TensorF32 out;
            f32_conv_relu(in, c, relu, out);
            const TensorF32 ref = NaiveConv(in, c, relu);
            ASSERT_EQ(out.v.size(), ref.v.size());
            for (std::size_t i = 0; i < ref.v.size(); ++i) ASSERT_NEAR(out.v[i], ref.v[i], 1e-5f) << i;
          }
        }
      }
    }
  }
}

TEST(CnnF32, MaxPoolAndUpsampleOnOddSizes) {
  const TensorF32 in = RandomTensor(5, 7, 3, 3);
  TensorF32 pooled, up;
  f32_maxpool2x2(in, pooled);
  ASSERT_EQ(pooled.h, 2);
  ASSERT_EQ(pooled.w, 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) {
        float m = -1e30f;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) m = std::fmax(m, in.at(2 * y + dy, 2 * x + dx, c));
        EXPECT_EQ(pooled.at(y, x, c), m);
      }
  f32_upsample2x_nearest(in, up);
  ASSERT_EQ(up.h, 10);
  ASSERT_EQ(up.w, 14);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 14; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(up.at(y, x, c), in.at(y >> 1, x >> 1, c));
  TensorF32 s = RandomTensor(1, 2, 2, 4);
  s.v = {0.0f, 2.0f, -3.0f, 40.0f};
  f32_sigmoid(s);
  EXPECT_FLOAT_EQ(s.v[0], 0.5f);
  EXPECT_NEAR(s.v[1], 1.0 / (1.0 + std::exp(-2.0)), 1e-7);
  EXPECT_NEAR(s.v[2], 1.0 / (1.0 + std::exp(3.0)), 1e-7);
  EXPECT_NEAR(s.v[3], 1.0f, 1e-7);
}

TEST(CnnF32, CorrelationMatchesDefinition) {
  const TensorF32 a = RandomTensor(4, 5, 6, 1), b = RandomTensor(4, 5, 6, 2);
  TensorF32 corr;
  f32_correlation(a, b, 2, corr);
  ASSERT_EQ(corr.c, 25);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x)
      for (int k = 0; k < 25; ++k) {
        const int dy = k / 5 - 2, dx = k % 5 - 2;
        double s = 0;
        if (y + dy >= 0 && y + dy < 4 && x + dx >= 0 && x + dx < 5)
          for (int c = 0; c < 6; ++c)
            s += static_cast<double>(a.at(y, x, c)) * static_cast<double>(b.at(y + dy, x + dx, c));
        EXPECT_NEAR(corr.at(y, x, k), s / 6.0, 1e-6);
      }
}

TEST(CnnF32, LambdaIsOneForUnchangedAndDropsForUnrelatedFrames) {
  const TensorF32 a = RandomTensor(6, 8, 16, 5, 0.0f, 1.0f);
  EXPECT_FLOAT_EQ(f32_similarity_lambda(a, a, 2), 1.0f);
  EXPECT_FLOAT_EQ(f32_similarity_lambda(a, a, 0), 1.0f);
  // A one-pixel shift is found within the search radius except at the entering border column.
  TensorF32 shifted = a;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 16; ++c) shifted.at(y, x, c) = a.at(y, x > 0 ? x - 1 : 0, c);
  const float l_shift = f32_similarity_lambda(a, shifted, 1);
  EXPECT_GT(l_shift, 0.95f);
  EXPECT_LE(l_shift, 1.0f);
  EXPECT_LT(f32_similarity_lambda(a, shifted, 0), l_shift);
  // Disjoint channel support: every cosine is 0.
  TensorF32 p = a, q = a;
  for (int i = 0; i < static_cast<int>(p.v.size()); ++i) (i % 16 < 8 ? q.v[i] : p.v[i]) = 0.0f;
  EXPECT_FLOAT_EQ(f32_similarity_lambda(p, q, 2), 0.0f);
  // No energy: unchanged if both frames are empty, a cut if only the current one is.
  TensorF32 zero = a;
  for (float& v : zero.v) v = 0.0f;
  EXPECT_FLOAT_EQ(f32_similarity_lambda(zero, zero, 1), 1.0f);
  EXPECT_FLOAT_EQ(f32_similarity_lambda(zero, a, 1), 0.0f);
  // Independent random features: strictly between 0 and 1.
  const float l_rand = f32_similarity_lambda(a, RandomTensor(6, 8, 16, 6, 0.0f, 1.0f), 1);
  EXPECT_GT(l_rand, 0.0f);
  EXPECT_LT(l_rand, 0.95f);
}

// lambda recomposed from f32_correlation's volume and the energies, as the header defines it.
TEST(CnnF32, LambdaEqualsItsDefinitionFromTheCorrelationVolume) {
  const TensorF32 a = RandomTensor(5, 6, 9, 21, 0.0f, 1.0f), b = RandomTensor(5, 6, 9, 22, 0.0f, 1.0f);
  for (int d : {0, 1, 2}) {
    TensorF32 corr;
    f32_correlation(a, b, d, corr);
    auto energy = [](const TensorF32& t, int y, int x) {
      double s = 0;
      for (int c = 0; c < t.c; ++c) s += static_cast<double>(t.at(y, x, c)) * static_cast<double>(t.at(y, x, c));
      return s / t.c;
    };
    double num = 0, den = 0;
    for (int y = 0; y < a.h; ++y)
      for (int x = 0; x < a.w; ++x) {
        double m = 0;
        for (int k = 0; k < (2 * d + 1) * (2 * d + 1); ++k) {
          const int by = y + k / (2 * d + 1) - d, bx = x + k % (2 * d + 1) - d;
          if (by < 0 || by >= a.h || bx < 0 || bx >= a.w) continue;
          m = std::fmax(m, static_cast<double>(corr.at(y, x, k)) / std::sqrt(energy(a, y, x) * energy(b, by, bx)));
        }
        num += energy(a, y, x) * m, den += energy(a, y, x);
      }
    EXPECT_NEAR(f32_similarity_lambda(a, b, d), num / den, 1e-6) << d;
  }
}

TEST(CnnF32, EmaFormula) {
  const float alpha = -2.0f, sig = 1.0f / (1.0f + std::exp(2.0f));
  EXPECT_FLOAT_EQ(AdaptiveEmaBeta(1.0f, alpha), sig);
  EXPECT_FLOAT_EQ(AdaptiveEmaBeta(0.0f, alpha), 1.0f);
  EXPECT_FLOAT_EQ(AdaptiveEmaBeta(0.5f, alpha), 1.0f - 0.5f * (1.0f - sig));
  float x[3] = {1.0f, -2.0f, 4.0f}, s[3] = {3.0f, 3.0f, -1.0f};
  f32_ema(x, 0.25f, 3, s);
  EXPECT_FLOAT_EQ(s[0], 0.25f * 1.0f + 0.75f * 3.0f);
  EXPECT_FLOAT_EQ(s[1], 0.25f * -2.0f + 0.75f * 3.0f);
  EXPECT_FLOAT_EQ(s[2], 0.25f * 4.0f + 0.75f * -1.0f);
}

TEST(CnnF32, ResizeAndMinMax) {
  TensorF32 in;
  in.Resize(2, 2, 1);
  in.v = {0.0f, 1.0f, 2.0f, 3.0f};
  TensorF32 out;
  f32_resize_bilinear(in, 4, 4, out);
  EXPECT_FLOAT_EQ(out.at(0, 0, 0), 0.0f);  // clamped corner
  EXPECT_FLOAT_EQ(out.at(3, 3, 0), 3.0f);
  EXPECT_FLOAT_EQ(out.at(1, 1, 0), 0.75f);  // (0.25, 0.25) between the four: 0.25*1 + 0.25*2
  std::uint8_t u8[16];
  f32_minmax_to_u8(out, u8);
  EXPECT_EQ(u8[0], 0);
  EXPECT_EQ(u8[15], 255);
  EXPECT_EQ(u8[5], 64);  // round(255 * 0.75 / 3)
}

}  // namespace
}  // namespace attslam::kernels::cnn
