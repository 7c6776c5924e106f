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

}  // namespace
}  // namespace attslam::kernels::cnn
