// The int8 SalNavNet against the fp32 reference (correlation coefficient of the saliency maps), every int8
// variant against the scalar one (bit-identical maps), and the calibration checks of QuantizeNetwork.
#include "kernels/cnn/salnavnet_q8.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/kernels/cnn/cnn_test_util.h"

namespace attslam::kernels::cnn {
namespace {

NetworkConfig Lite() {
  NetworkConfig c;
  c.height = 48, c.width = 64, c.width_multiplier = 0.25f;
  return c;
}

ActivationRanges Calibrate(NetworkF32& net, int frames) {
  ActivationRanges r;
  for (int t = 0; t < frames; ++t) {
    const auto img = testing::SmoothFrame(net.config().height, net.config().width, 3 * t, 9);
    net.Forward(img.data(), &r);
  }
  net.Reset();
  return r;
}

TEST(SalNavNetQ8, RejectsBadCalibrationRanges) {
  const NetworkConfig c = Lite();
  ActivationRanges r;
  for (float& m : r.max_out) m = 1.0f;
  r.max_out[5] = 0.0f;
  const auto q = QuantizeNetwork(c, RandomNetworkWeights(c, 1), r);
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.status().message().find("max_out[5]"), std::string::npos) << q.status().ToString();
}

TEST(SalNavNetQ8, TracksTheFp32NetworkAndEveryVariantAgrees) {
  const NetworkConfig c = Lite();
  const NetworkWeights weights = RandomNetworkWeights(c, 11);
  NetworkF32 f32(c, weights);
  const ActivationRanges ranges = Calibrate(f32, 3);
  const auto q = QuantizeNetwork(c, weights, ranges);
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  std::vector<NetworkQ8> nets;
  for (QVariant v : SupportedQVariants()) nets.emplace_back(c, *q, v);
  for (int t = 0; t < 4; ++t) {
    const auto img = testing::SmoothFrame(c.height, c.width, t == 2 ? 1 : t);  // frame 2 repeats frame 1
    const TensorF32 ref = f32.Forward(img.data());
    const TensorF32 out = nets[0].Forward(img.data());
    const double cc = testing::CorrelationCoefficient(ref.v, out.v);
    std::printf("frame %d: CC(int8, fp32) = %.4f, lambda fp32 %.4f int8 %.4f\n", t, cc,
                static_cast<double>(f32.last_lambda()), static_cast<double>(nets[0].last_lambda()));
    EXPECT_GE(cc, 0.98) << "frame " << t;
    EXPECT_NEAR(nets[0].last_lambda(), f32.last_lambda(), 0.05) << "frame " << t;
    if (t == 2) {
      EXPECT_FLOAT_EQ(nets[0].last_lambda(), 1.0f);
    }
    for (std::size_t i = 1; i < nets.size(); ++i) {
      const TensorF32& o = nets[i].Forward(img.data());
      ASSERT_EQ(o.v, out.v) << QVariantName(nets[i].variant()) << " frame " << t;
      ASSERT_EQ(nets[i].last_lambda(), nets[0].last_lambda());
    }
  }
}

// Whole network, every variant against scalar, bit for bit (saliency map, lambda, beta) over a short panning clip
// with a repeated frame, on a second shape (x0.5 width, 32x48: an odd 2x3 encoder output) and the displacement
// radii 0 and 3, so every kernel of each variant (convs, pool, upsample, lambda, EMA) is on the compared path.
TEST(SalNavNetQ8, EveryVariantEqualsScalarOverAClip) {
  for (int d : {0, 3}) {
    NetworkConfig c;
    c.height = 32, c.width = 48, c.width_multiplier = 0.5f, c.max_displacement = d;
    const NetworkWeights weights = RandomNetworkWeights(c, 21 + d);
    NetworkF32 f32(c, weights);
    const auto q = QuantizeNetwork(c, weights, Calibrate(f32, 2));
    ASSERT_TRUE(q.ok()) << q.status().ToString();
    std::vector<NetworkQ8> nets;
    for (QVariant v : SupportedQVariants()) nets.emplace_back(c, *q, v);
    int partial_lambdas = 0;
    for (int t = 0; t < 5; ++t) {
      const auto img = testing::SmoothFrame(c.height, c.width, t == 3 ? 4 : 2 * t, 5);  // frame 3 repeats 2
      const TensorF32 ref = nets[0].Forward(img.data());
      partial_lambdas += nets[0].last_lambda() > 0.0f && nets[0].last_lambda() < 1.0f;
      for (std::size_t i = 1; i < nets.size(); ++i) {
        const TensorF32& o = nets[i].Forward(img.data());
        ASSERT_EQ(o.v, ref.v) << QVariantName(nets[i].variant()) << " d" << d << " frame " << t;
        ASSERT_EQ(nets[i].last_lambda(), nets[0].last_lambda()) << QVariantName(nets[i].variant()) << " frame " << t;
        ASSERT_EQ(nets[i].last_beta(), nets[0].last_beta()) << QVariantName(nets[i].variant()) << " frame " << t;
      }
    }
    EXPECT_GE(partial_lambdas, 1) << "d" << d;
  }
}

}  // namespace
}  // namespace attslam::kernels::cnn
