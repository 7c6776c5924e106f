// int8 kernels: the scalar reference against a naive integer implementation written from the formula in
// qu8_conv.h, and every SIMD variant this CPU has against the scalar reference, exactly, on swept shapes.
#include "kernels/cnn/qu8_conv.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "kernels/cnn/cnn_f32.h"

namespace attslam::kernels::cnn {
namespace {

struct Case {
  int k, cin, cout, h, w;
};

QConvWeights RandomQWeights(int k, int cin, int cout, std::mt19937& rng) {
  QConvWeights q;
  q.k = k, q.cin = cin, q.cout = cout;
  std::uniform_int_distribution<int> wd(-127, 127), bd(-200000, 200000);
  std::uniform_real_distribution<double> md(1e-5, 0.02);
  q.w.resize(static_cast<std::size_t>(cout) * k * k * cin);
  for (auto& v : q.w) v = static_cast<std::int8_t>(wd(rng));
  // Extremes, where VPMADDUBSW would saturate: 255 * 127 * 2 > 32767.
  if (!q.w.empty()) q.w[0] = 127, q.w.back() = -127;
  for (int co = 0; co < cout; ++co) {
    q.bias.push_back(bd(rng));
    q.requant.push_back(MakeRequant(md(rng)));
  }
  return q;
}

// Padded input buffer (1-pixel zero border for 3x3), `pstride` bytes per pixel, random interior incl. 0 and 255.
struct Input {
  std::vector<std::uint8_t> buf;
  int h, w, c, pstride, pad;
  std::size_t rs() const { return static_cast<std::size_t>(w + 2 * pad) * pstride; }
  const std::uint8_t* origin() const { return buf.data(); }
  std::uint8_t at(int y, int x, int ch) const {  // image coordinates, 0 outside
    if (y < 0 || y >= h || x < 0 || x >= w) return 0;
    return buf[(y + pad) * rs() + (x + pad) * pstride + ch];
  }
};
Input RandomInput(int h, int w, int c, int pad, std::mt19937& rng) {
  Input in{{}, h, w, c, RoundUp(c, 4) + 4, pad};  // pixel stride wider than cin_pad: strides are honoured
  in.buf.assign(in.rs() * (h + 2 * pad), 0);
  std::uniform_int_distribution<int> ad(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int ch = 0; ch < c; ++ch) {
        const int r = ad(rng);
        in.buf[(y + pad) * in.rs() + (x + pad) * in.pstride + ch] = static_cast<std::uint8_t>(r < 20 ? 255 : r);
      }
  return in;
}

// Naive integer conv from the formula, with its own rounding via floor division in 128 bits.
std::int64_t NaiveAcc(const Input& in, const QConvWeights& q, int y, int x, int co) {
  const int p = (q.k - 1) / 2;
  std::int64_t acc = q.bias[co];
  for (int ci = 0; ci < q.cin; ++ci)
    for (int ky = 0; ky < q.k; ++ky)
      for (int kx = 0; kx < q.k; ++kx)
        acc += static_cast<std::int64_t>(in.at(y + ky - p, x + kx - p, ci)) *
               q.w[((static_cast<std::size_t>(co) * q.k + ky) * q.k + kx) * q.cin + ci];
  return acc;
}
__extension__ typedef __int128 Int128;
int NaiveRequant(std::int64_t acc, Requant r) {
  const Int128 num = static_cast<Int128>(acc) * r.multiplier;
  const Int128 den = static_cast<Int128>(1) << r.shift;
  const Int128 t = num + den / 2;  // floor(t / den): division truncates toward zero
  const Int128 fl = t / den - ((t % den != 0 && t < 0) ? 1 : 0);
  return fl < 0 ? 0 : (fl > 255 ? 255 : static_cast<int>(fl));
}

void RunConv(QVariant v, const Input& in, const QConvWeights& q, bool u8, std::vector<std::uint8_t>& o8,
             std::vector<std::int32_t>& o32) {
  const PackedConv pw = PackConv(q, v);
  QConvArgs a;
  a.in = in.origin() + (q.k == 1 ? in.rs() * in.pad + in.pad * in.pstride : 0);
  a.in_row_stride = in.rs(), a.in_pixel_stride = in.pstride;
  a.out_h = in.h, a.out_w = in.w;
  const int ops = q.cout + 3;  // output pixel stride wider than cout; the gap must stay untouched
  a.out_row_stride = static_cast<std::size_t>(in.w) * ops + 5, a.out_pixel_stride = ops;
  const std::size_t n = a.out_row_stride * in.h;
  if (u8) {
    o8.assign(n, 0xab);
    a.out_u8 = o8.data();
  } else {
    o32.assign(n, -12345);
    a.out_i32 = o32.data();
  }
  SelectQConv(v)(a, pw);
}

std::vector<Case> Sweep() {
  std::vector<Case> cases;
  for (int k : {1, 3})
    for (int cin : {1, 3, 4, 5, 17, 36, 67})
      for (int cout : {1, 7, 8, 9, 17, 33})
        for (auto [h, w] : {std::pair{1, 1}, {2, 5}, {5, 3}, {3, 9}}) cases.push_back({k, cin, cout, h, w});
  cases.push_back({3, 128, 64, 4, 6});
  return cases;
}

TEST(Qu8Conv, VariantSelectionStaysInsideTheForcedLevel) {
  EXPECT_EQ(BestQVariant(Isa::kScalar), QVariant::kScalar);
  const auto supported = SupportedQVariants();
  ASSERT_FALSE(supported.empty());
  EXPECT_EQ(supported.front(), QVariant::kScalar);
  for (Isa isa : SupportedIsas()) {
    const QVariant v = BestQVariant(isa);
    EXPECT_TRUE(QVariantSupported(v)) << QVariantName(v);
    EXPECT_NE(std::find(supported.begin(), supported.end(), v), supported.end());
    if (isa == Isa::kAvx2) {
      EXPECT_TRUE(v == QVariant::kAvx2 || v == QVariant::kAvxVnni || v == QVariant::kAvx512Vnni);
    }
    if (isa == Isa::kNeon) {
      EXPECT_TRUE(v == QVariant::kNeon || v == QVariant::kNeonDot);
    }
  }
  const CpuFeatures& cpu = DetectCpuFeatures();
  if (cpu.avx512vnni) {
    EXPECT_EQ(BestQVariant(Isa::kAvx2), QVariant::kAvx512Vnni);
  }
  if (cpu.neon_dotprod) {
    EXPECT_EQ(BestQVariant(Isa::kNeon), QVariant::kNeonDot);
  }
}

TEST(Qu8Conv, RequantMultiplierIsAccurate) {
  for (double real : {1e-7, 3.3e-4, 0.01, 0.49999, 0.5, 0.75, 1.0, 3.7, 1000.0}) {
    const Requant r = MakeRequant(real);
    EXPECT_GE(r.shift, 1);
    EXPECT_LE(r.shift, 62);
    EXPECT_NEAR(std::ldexp(static_cast<double>(r.multiplier), -r.shift) / real, 1.0, 1e-9) << real;
  }
  const Requant half = MakeRequant(0.5);
  EXPECT_EQ(RequantizeRelu(3, half), 2);   // 1.5 rounds half up
  EXPECT_EQ(RequantizeRelu(5, half), 3);   // 2.5 -> 3
  EXPECT_EQ(RequantizeRelu(-3, half), 0);  // ReLU
  EXPECT_EQ(RequantizeRelu(1000, half), 255);
}

TEST(Qu8Conv, ScalarEqualsNaiveIntegerConv) {
  std::mt19937 rng(42);
  for (const Case& c : Sweep()) {
    const Input in = RandomInput(c.h, c.w, c.cin, c.k == 3 ? 1 : 0, rng);
    const QConvWeights q = RandomQWeights(c.k, c.cin, c.cout, rng);
    std::vector<std::uint8_t> o8;
    std::vector<std::int32_t> o32;
    RunConv(QVariant::kScalar, in, q, false, o8, o32);
    RunConv(QVariant::kScalar, in, q, true, o8, o32);
    const std::size_t ops = c.cout + 3, ors = static_cast<std::size_t>(c.w) * ops + 5;
    for (int y = 0; y < c.h; ++y)
      for (int x = 0; x < c.w; ++x)
        for (int co = 0; co < c.cout + 3; ++co) {
          const std::size_t o = y * ors + x * ops + co;
          if (co >= c.cout) {
            ASSERT_EQ(o8[o], 0xab);
            ASSERT_EQ(o32[o], -12345);
            continue;
          }
          const std::int64_t acc = NaiveAcc(in, q, y, x, co);
          ASSERT_EQ(o32[o], acc) << c.k << " " << c.cin << " " << c.cout;
          ASSERT_EQ(o8[o], NaiveRequant(acc, q.requant[co])) << c.k << " " << c.cin << " " << c.cout;
        }
  }
}

TEST(Qu8Conv, EveryVariantEqualsScalarExactly) {
  const auto variants = SupportedQVariants();
  std::printf("variants:");
  for (QVariant v : variants) std::printf(" %s", std::string(QVariantName(v)).c_str());
  std::printf("\n");
  std::mt19937 rng(7);
  for (const Case& c : Sweep()) {
    const Input in = RandomInput(c.h, c.w, c.cin, c.k == 3 ? 1 : 0, rng);
    const QConvWeights q = RandomQWeights(c.k, c.cin, c.cout, rng);
    for (bool u8 : {true, false}) {
      std::vector<std::uint8_t> r8, o8;
      std::vector<std::int32_t> r32, o32;
      RunConv(QVariant::kScalar, in, q, u8, r8, r32);
      for (QVariant v : variants) {
        RunConv(v, in, q, u8, o8, o32);
        ASSERT_EQ(o8, r8) << QVariantName(v) << " k" << c.k << " cin" << c.cin << " cout" << c.cout << " " << c.h << "x"
                          << c.w;
        ASSERT_EQ(o32, r32) << QVariantName(v) << " k" << c.k << " cin" << c.cin << " cout" << c.cout;
      }
    }
  }
}

TEST(Qu8Conv, PoolUpsampleLambdaEma) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> ad(0, 255);
  const int h = 5, w = 7, c = 6;
  std::vector<std::uint8_t> a(h * w * c), b(h * w * c);
  for (auto& v : a) v = static_cast<std::uint8_t>(ad(rng));
  for (auto& v : b) v = static_cast<std::uint8_t>(ad(rng) / 2);
  TensorF32 fa, fb;
  fa.Resize(h, w, c), fb.Resize(h, w, c);
  for (std::size_t i = 0; i < a.size(); ++i) fa.v[i] = 0.01f * a[i], fb.v[i] = 0.01f * b[i];
  // Pool and upsample commute with the (monotone, positive-scale) quantisation.
  std::vector<std::uint8_t> pooled(2 * 3 * c), up(10 * 14 * c);
  u8_maxpool2x2__scalar(a.data(), w * c, c, h, w, c, pooled.data(), 3 * c, c);
  u8_upsample2x__scalar(a.data(), w * c, c, h, w, c, up.data(), 14 * c, c);
  TensorF32 fp, fu;
  f32_maxpool2x2(fa, fp);
  f32_upsample2x_nearest(fa, fu);
  for (std::size_t i = 0; i < pooled.size(); ++i) EXPECT_FLOAT_EQ(0.01f * pooled[i], fp.v[i]);
  for (std::size_t i = 0; i < up.size(); ++i) EXPECT_FLOAT_EQ(0.01f * up[i], fu.v[i]);
  // lambda is scale-free: the u8 version equals the fp32 one on the dequantised features.
  for (int d : {0, 1, 2}) {
    EXPECT_NEAR(qu8_similarity_lambda__scalar(a.data(), b.data(), h, w, c, d), f32_similarity_lambda(fa, fb, d), 1e-5);
    EXPECT_FLOAT_EQ(qu8_similarity_lambda__scalar(a.data(), a.data(), h, w, c, d), 1.0f);
  }
  // EMA: S = beta acc s + (1 - beta) S, u8 = clamp(round(S / s_out)).
  const std::int32_t acc[4] = {100, -50, 4000, 7};
  const float scale[2] = {0.5f, 0.25f};
  float state[4] = {10.0f, 10.0f, -30.0f, 0.0f};
  std::uint8_t out[4];
  qs32_ema_relu_qu8__scalar(acc, scale, 1, 2, 2, 0.25f, 1.0f / 2.0f, state, out, 4, 2);
  const float expect[4] = {0.25f * 50 + 0.75f * 10, 0.25f * -12.5f + 0.75f * 10, 0.25f * 2000 - 0.75f * 30,
                           0.25f * 1.75f};
  for (int i = 0; i < 4; ++i) {
    EXPECT_FLOAT_EQ(state[i], expect[i]);
    EXPECT_EQ(out[i], static_cast<int>(std::fmin(255.0f, std::fmax(0.0f, std::nearbyint(expect[i] / 2)))));
  }
}

}  // namespace
}  // namespace attslam::kernels::cnn
