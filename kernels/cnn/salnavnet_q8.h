// The int8 SalNavNet: the graph of salnavnet.h on u8 activations and s8 weights (qu8_conv.h).
//
// Quantisation (post-training, calibration ranges given as input):
//   weights   s_w[co] = max_{ky,kx,ci} |w| / 127 per output channel, w_q = round(w / s_w) in [-127, 127]
//   acts      s_i = max_out[i] / 255 for conv i's u8 output (zero point 0: ReLU outputs are >= 0)
//   bias      b_q = round(b / (s_in s_w[co])),  requant multiplier s_in s_w[co] / s_out (MakeRequant)
//   input     raw BGR bytes, scale 1; the mean is folded into conv 0's bias, b_q -= sum_{t,ci} w_q mean[ci], and
//             the image border is padded with round(mean) (the fp32 net pads the mean-subtracted image with 0, so
//             border taps differ by at most 0.5 grey level).
//   EMA conv  outputs int32; x = acc s_in s_w[co] (fp32), S = beta x + (1 - beta) S, u8 = round(max(S,0) / s_13).
//   final 1x1 outputs int32; logit = acc s_in s_w -> sigmoid.
//   lambda    from the u8 conv-12 outputs of frames t and t-1 (qu8_similarity_lambda__scalar).
// Every kernel (convs and the non-conv ops) is the chosen variant's (SelectQConv, SelectQOps); all variants give
// bit-identical outputs.
// Buffers: two ping-pong padded u8 activation buffers sized for the largest layer, the int32 accumulators, the EMA
// state and two encoder copies, all allocated at construction: Forward does not allocate.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/cnn/qu8_conv.h"
#include "kernels/cnn/salnavnet.h"

namespace attslam::kernels::cnn {

struct QuantizedWeights {
  std::vector<QConvWeights> convs;            // kNumConvs
  std::vector<std::vector<float>> acc_scale;  // per conv, per output channel: s_in s_w[co]
  std::vector<float> out_scale;  // per conv: s_out of its u8 output (EMA conv: after the EMA; 0 for conv 26)
  float alpha = 0.0f;
};
// Errors (InvalidArgument naming the conv) when a calibration range is not positive and finite.
Result<QuantizedWeights> QuantizeNetwork(const NetworkConfig& config, const NetworkWeights& weights,
                                         const ActivationRanges& ranges);

class NetworkQ8 {
 public:
  NetworkQ8(const NetworkConfig& config, const QuantizedWeights& weights, QVariant variant);

  const TensorF32& Forward(const std::uint8_t* bgr);
  void Reset() { has_prev_ = false; }
  float last_lambda() const { return lambda_; }
  float last_beta() const { return beta_; }
  QVariant variant() const { return variant_; }

 private:
  struct Padded {
    std::vector<std::uint8_t> buf;
    int h = 0, w = 0, c = 0;             // interior size, channels per pixel (multiple of 4)
    void Shape(int nh, int nw, int nc);  // sets the size and zeroes the border; never reallocates once sized
    std::size_t row_stride() const { return static_cast<std::size_t>(w + 2) * c; }
    std::uint8_t* interior() { return buf.data() + row_stride() + c; }
  };

  NetworkConfig config_;
  QVariant variant_;
  QConvFn conv_fn_;
  QOps qops_;  // pool, upsample, lambda and EMA of the same variant
  std::vector<ConvSpec> specs_;
  std::vector<GraphOp> ops_;
  std::vector<PackedConv> packed_;
  std::vector<std::vector<float>> acc_scale_;
  std::vector<float> out_scale_;
  float alpha_ = 0.0f;
  Padded input_, a_, b_;
  std::vector<std::int32_t> acc_;
  std::vector<float> state_;
  std::vector<std::uint8_t> enc_[2];
  int cur_ = 0;
  bool has_prev_ = false;
  float lambda_ = 0.0f, beta_ = 1.0f;
  TensorF32 out_;
};

}  // namespace attslam::kernels::cnn
