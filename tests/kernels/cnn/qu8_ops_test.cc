// The non-conv int8 ops (max-pool, upsample, similarity lambda, EMA + requantisation): every variant this CPU has
// against the scalar reference, bit for bit, on swept shapes (odd sizes, channel counts off every SIMD width,
// pixel strides wider than c whose gap bytes must stay untouched, displacements 0..3).
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "kernels/cnn/qu8_conv.h"

namespace attslam::kernels::cnn {
namespace {

constexpr int kChannels[] = {1, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 32, 33, 63, 64, 65, 100, 130};
constexpr std::pair<int, int> kSizes[] = {{1, 1}, {2, 2}, {3, 5}, {5, 3}, {4, 7}, {7, 9}};

std::vector<std::uint8_t> RandomBytes(std::size_t n, std::mt19937& rng) {
  std::uniform_int_distribution<int> d(0, 255);
  std::vector<std::uint8_t> v(n);
  for (auto& x : v) {
    const int r = d(rng);
    x = static_cast<std::uint8_t>(r < 16 ? 0 : (r < 32 ? 255 : r));  // plenty of both extremes
  }
  return v;
}

std::vector<QVariant> SimdVariants() {
  std::vector<QVariant> v = SupportedQVariants();
  v.erase(v.begin());  // scalar
  return v;
}

TEST(Qu8Ops, SelectQOpsGivesScalarForScalarAndSimdOtherwise) {
  const QOps s = SelectQOps(QVariant::kScalar);
  EXPECT_EQ(s.maxpool2x2, &u8_maxpool2x2__scalar);
  EXPECT_EQ(s.upsample2x, &u8_upsample2x__scalar);
  EXPECT_EQ(s.similarity_lambda, &qu8_similarity_lambda__scalar);
  EXPECT_EQ(s.ema_relu, &qs32_ema_relu_qu8__scalar);
  for (QVariant v : SimdVariants()) {
    const QOps o = SelectQOps(v);
    EXPECT_NE(o.maxpool2x2, &u8_maxpool2x2__scalar) << QVariantName(v);
    EXPECT_NE(o.upsample2x, &u8_upsample2x__scalar) << QVariantName(v);
    EXPECT_NE(o.similarity_lambda, &qu8_similarity_lambda__scalar) << QVariantName(v);
    EXPECT_NE(o.ema_relu, &qs32_ema_relu_qu8__scalar) << QVariantName(v);
  }
}

// Pool and upsample with pixel strides c + 3 and row strides with 5 bytes of slack, in and out.
TEST(Qu8Ops, PoolAndUpsampleEveryVariantEqualsScalarExactly) {
  std::mt19937 rng(5);
  int cases = 0;
  for (int c : kChannels) {
    for (auto [h, w] : kSizes) {
      const std::size_t ips = c + 3, irs = w * ips + 5;
      const std::vector<std::uint8_t> in = RandomBytes(irs * h, rng);
      for (bool up : {false, true}) {
        const int oh = up ? 2 * h : h / 2, ow = up ? 2 * w : w / 2;
        const std::size_t ops = c + 3, ors = ow * ops + 5, n = ors * oh + 1;
        std::vector<std::uint8_t> ref(n, 0xab), out;
        const QOps s = SelectQOps(QVariant::kScalar);
        (up ? s.upsample2x : s.maxpool2x2)(in.data(), irs, ips, h, w, c, ref.data(), ors, ops);
        for (QVariant v : SimdVariants()) {
          out.assign(n, 0xab);
          const QOps o = SelectQOps(v);
          (up ? o.upsample2x : o.maxpool2x2)(in.data(), irs, ips, h, w, c, out.data(), ors, ops);
          ASSERT_EQ(out, ref) << QVariantName(v) << (up ? " upsample " : " maxpool ") << h << "x" << w << "x" << c;
        }
        ++cases;
      }
    }
  }
  // The scalar pool itself: every output is the max of its 2x2 window; the gap bytes are untouched.
  const int h = 3, w = 5, c = 3;
  const std::vector<std::uint8_t> in = RandomBytes(h * w * c, rng);
  std::vector<std::uint8_t> out(2 * 4 + 1, 0xab);
  u8_maxpool2x2__scalar(in.data(), w * c, c, h, w, c, out.data(), 2 * 4, 4);
  for (int x = 0; x < 2; ++x)
    for (int ch = 0; ch < c; ++ch) {
      auto at = [&](int yy, int xx) { return in[(yy * w + xx) * c + ch]; };
      EXPECT_EQ(out[x * 4 + ch],
                std::max(std::max(at(0, 2 * x), at(0, 2 * x + 1)), std::max(at(1, 2 * x), at(1, 2 * x + 1))));
    }
  EXPECT_EQ(out[3], 0xab);
  EXPECT_EQ(out[8], 0xab);
  EXPECT_EQ(cases, 2 * static_cast<int>(std::size(kChannels) * std::size(kSizes)));
}

// Frames b: a with a few shifted / rescaled / zeroed pixels, so that m spans (0, 1], ties at 1 occur (b = a) and
// both the ea == 0 and eb == 0 branches run.
TEST(Qu8Ops, SimilarityLambdaEveryVariantEqualsScalarExactly) {
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> pick(0, 9);
  int nontrivial = 0;
  for (int c : kChannels) {
    for (auto [h, w] : kSizes) {
      std::vector<std::uint8_t> a = RandomBytes(static_cast<std::size_t>(h) * w * c, rng), b = a;
      for (int p = 0; p < h * w; ++p) {
        const int r = pick(rng);
        std::uint8_t* pa = a.data() + p * c;
        std::uint8_t* pb = b.data() + p * c;
        if (r == 0) std::memset(pa, 0, c);
        if (r == 1) std::memset(pb, 0, c);
        if (r >= 2 && r < 6) {
          for (int ch = 0; ch < c; ++ch) pb[ch] = static_cast<std::uint8_t>((pb[ch] * (r + 1)) / 7 + (ch % r));
        }
      }
      for (const auto* second : {&b, &a}) {
        for (int d = 0; d <= 3; ++d) {
          const float ref = qu8_similarity_lambda__scalar(a.data(), second->data(), h, w, c, d);
          ASSERT_GE(ref, 0.0f);
          ASSERT_LE(ref, 1.0f);
          nontrivial += ref > 0.0f && ref < 1.0f;
          for (QVariant v : SimdVariants()) {
            const float got = SelectQOps(v).similarity_lambda(a.data(), second->data(), h, w, c, d);
            ASSERT_EQ(std::memcmp(&got, &ref, sizeof got), 0)
                << QVariantName(v) << " " << h << "x" << w << "x" << c << " d" << d << ": " << got << " vs " << ref;
          }
        }
      }
    }
  }
  EXPECT_GT(nontrivial, 100);
  // All-zero frames: lambda = 1 when both are empty, 0 when only a is.
  const std::vector<std::uint8_t> zero(4 * 5 * 17, 0), one(4 * 5 * 17, 1);
  for (QVariant v : SupportedQVariants()) {
    EXPECT_EQ(SelectQOps(v).similarity_lambda(zero.data(), zero.data(), 4, 5, 17, 2), 1.0f) << QVariantName(v);
    EXPECT_EQ(SelectQOps(v).similarity_lambda(zero.data(), one.data(), 4, 5, 17, 2), 0.0f) << QVariantName(v);
  }
}

// Three EMA steps carrying the state, per variant, against scalar: states bit-identical, outputs byte-identical,
// gap bytes untouched. acc_scale 1 with inv_out_scale 0.5 puts many values exactly on .5 (round-half-even ties).
TEST(Qu8Ops, EmaReluEveryVariantEqualsScalarExactly) {
  std::mt19937 rng(13);
  std::uniform_int_distribution<std::int32_t> ad(-3000000, 3000000), small(-40, 600);
  std::uniform_real_distribution<float> sd(1e-5f, 2e-4f), st(-300.0f, 300.0f);
  for (int c : kChannels) {
    for (auto [h, w] : kSizes) {
      for (int mode = 0; mode < 2; ++mode) {
        const std::size_t n = static_cast<std::size_t>(h) * w * c;
        std::vector<float> scale(c), state0(n);
        for (float& s : scale) s = mode == 0 ? sd(rng) : 1.0f;
        for (float& s : state0) s = st(rng);
        const float inv = mode == 0 ? 1.7f : 0.5f;
        const std::size_t ops = c + 3, ors = w * ops + 5, on = ors * h;
        std::vector<float> ref_state = state0;
        std::vector<std::vector<std::int32_t>> accs(3, std::vector<std::int32_t>(n));
        for (auto& acc : accs)
          for (auto& v : acc) v = mode == 0 ? ad(rng) : small(rng);
        const float betas[3] = {1.0f, 0.3f, 0.8675309f};
        std::vector<std::vector<std::uint8_t>> ref_out(3, std::vector<std::uint8_t>(on, 0xab));
        for (int t = 0; t < 3; ++t) {
          qs32_ema_relu_qu8__scalar(accs[t].data(), scale.data(), h, w, c, betas[t], inv, ref_state.data(),
                                    ref_out[t].data(), ors, ops);
        }
        for (QVariant v : SimdVariants()) {
          std::vector<float> state = state0;
          for (int t = 0; t < 3; ++t) {
            std::vector<std::uint8_t> out(on, 0xab);
            SelectQOps(v).ema_relu(accs[t].data(), scale.data(), h, w, c, betas[t], inv, state.data(), out.data(), ors,
                                   ops);
            ASSERT_EQ(out, ref_out[t]) << QVariantName(v) << " " << h << "x" << w << "x" << c << " step " << t;
          }
          ASSERT_EQ(std::memcmp(state.data(), ref_state.data(), n * sizeof(float)), 0)
              << QVariantName(v) << " " << h << "x" << w << "x" << c;
        }
      }
    }
  }
}

}  // namespace
}  // namespace attslam::kernels::cnn
