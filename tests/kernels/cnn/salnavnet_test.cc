// The fp32 SalNavNet graph: shapes, configuration errors, and the adaptive EMA / lambda equations over a 5-frame
// clip recomputed from the network's public intermediate results.
#include "kernels/cnn/salnavnet.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/kernels/cnn/cnn_test_util.h"

namespace attslam::kernels::cnn {
namespace {

NetworkConfig Lite(int h = 48, int w = 64) {
  NetworkConfig c;
  c.height = h, c.width = w, c.width_multiplier = 0.25f, c.max_displacement = 2;
  return c;
}

TEST(SalNavNet, ConfigValidationNamesTheField) {
  NetworkConfig c = Lite();
  EXPECT_TRUE(c.Validate().ok());
  c.height = 40;
  EXPECT_NE(c.Validate().message().find("NetworkConfig.height"), std::string::npos);
  c = Lite();
  c.width_multiplier = 0.0f;
  EXPECT_NE(c.Validate().message().find("width_multiplier"), std::string::npos);
  c = Lite();
  c.max_displacement = -1;
  EXPECT_NE(c.Validate().message().find("max_displacement"), std::string::npos);
}

TEST(SalNavNet, GraphShapes) {
  const auto full = ConvSpecs(NetworkConfig{});
  ASSERT_EQ(full.size(), static_cast<std::size_t>(kNumConvs));
  EXPECT_EQ(full[0].cin, 3);
  EXPECT_EQ(full[12].cout, 512);
  EXPECT_EQ(full[19].cin, 512);
  EXPECT_EQ(full[19].cout, 256);
  EXPECT_EQ(full[25].cout, 64);
  EXPECT_EQ(full[26].k, 1);
  EXPECT_EQ(full[26].cout, 1);
  EXPECT_FALSE(full[kEmaConv].relu);
  EXPECT_FALSE(full[26].relu);
  const auto lite = ConvSpecs(Lite());
  EXPECT_EQ(lite[0].cout, 16);
  EXPECT_EQ(lite[12].cout, 128);
  // VGG-16 without pool5 plus the decoder at 192x256: 39.95 GMAC (computed by hand per layer).
  EXPECT_NEAR(NetworkMacs(NetworkConfig{}) / 1e9, 39.95, 0.01);
  EXPECT_NEAR(NetworkMacs(Lite(192, 256)) / NetworkMacs(NetworkConfig{}), 1.0 / 16.0, 0.002);
}

TEST(SalNavNet, FullWidthRunsOnASmallFrame) {
  NetworkConfig c;
  c.height = 16, c.width = 32;
  NetworkF32 net(c, RandomNetworkWeights(c, 3));
  const auto img = testing::SmoothFrame(16, 32, 0);
  const TensorF32& out = net.Forward(img.data());
  ASSERT_EQ(out.h, 16);
  ASSERT_EQ(out.w, 32);
  ASSERT_EQ(out.c, 1);
  for (float v : out.v) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(v, 1.0f);
  }
  EXPECT_EQ(net.encoder_output().h, 1);
  EXPECT_EQ(net.encoder_output().c, 512);
}

TEST(SalNavNet, AdaptiveEmaFollowsTheFormulasOverAFiveFrameClip) {
  const NetworkConfig c = Lite();
  const NetworkWeights weights = RandomNetworkWeights(c, 7);
  NetworkF32 net(c, weights);
  const float sig = 1.0f / (1.0f + std::exp(-weights.alpha));
  // Frames 0, 1, 1 (repeat), 5 (a jump), 6.
  const int shifts[5] = {0, 1, 1, 5, 6};
  TensorF32 prev_enc, prev_state;
  for (int t = 0; t < 5; ++t) {
    const auto img = testing::SmoothFrame(c.height, c.width, shifts[t]);
    net.Forward(img.data());
    const TensorF32 enc = net.encoder_output();
    const float lambda = t == 0 ? 0.0f : f32_similarity_lambda(enc, prev_enc, c.max_displacement);
    EXPECT_FLOAT_EQ(net.last_lambda(), lambda) << "frame " << t;
    const float beta = 1.0f - lambda * (1.0f - sig);
    EXPECT_FLOAT_EQ(net.last_beta(), beta) << "frame " << t;
    // x_t: the EMA conv's pre-activation, recomputed from the encoder output.
    TensorF32 x;
    f32_conv_relu(enc, weights.convs[kEmaConv], false, x);
    const TensorF32& s = net.ema_state();
    ASSERT_EQ(s.v.size(), x.v.size());
    for (std::size_t i = 0; i < x.v.size(); ++i) {
      const float expected = t == 0 ? x.v[i] : beta * x.v[i] + (1.0f - beta) * prev_state.v[i];
      ASSERT_NEAR(s.v[i], expected, 1e-5f * (1.0f + std::fabs(expected))) << "frame " << t << " i " << i;
    }
    if (t == 2) {
      EXPECT_FLOAT_EQ(lambda, 1.0f);  // an unchanged frame gives SalEMA's fixed beta
      EXPECT_FLOAT_EQ(net.last_beta(), sig);
    }
    if (t == 1) {
      EXPECT_GT(lambda, 0.5f);
    }
    prev_enc = enc;
    prev_state = s;
  }
  // Reset: the next frame starts a new clip (lambda 0, beta 1).
  net.Reset();
  const auto img = testing::SmoothFrame(c.height, c.width, 0);
  net.Forward(img.data());
  EXPECT_EQ(net.last_lambda(), 0.0f);
  EXPECT_EQ(net.last_beta(), 1.0f);
}

}  // namespace
}  // namespace attslam::kernels::cnn
