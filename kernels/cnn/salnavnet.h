// SalNavNet graph (SalEMA's VGG-16 encoder-decoder + frame-correlation module + adaptive EMA), fp32 reference.
//
//   encoder: conv64 conv64 P conv128 conv128 P conv256 x3 P conv512 x3 P conv512 x3      (3x3 pad 1 + ReLU, P = 2x2/2)
//   decoder: conv512* conv512 conv512 U conv512 x3 U conv256 x3 U conv128 x2 U conv64 x2 conv1x1->1, sigmoid
//   (U = nearest 2x upsampling; * = the adaptive EMA acts on this conv's pre-activation, then ReLU)
// Frame correlation: lambda_t = f32_similarity_lambda(enc_t, enc_{t-1}) on the post-ReLU encoder output (cnn_f32.h);
// the first frame after construction or Reset() has lambda = 0, so S_1 = x_1.
// EMA: beta_t = 1 - lambda_t (1 - sigmoid(alpha)),  S_t = beta_t x_t + (1 - beta_t) S_{t-1}.
//
// Input: BGR u8, HWC, at the network size (height, width multiples of 16); the mean [103.939, 116.779, 123.68] is
// subtracted, no scaling. Output: the sigmoid map at network size (values in (0, 1)); f32_resize_bilinear and
// f32_minmax_to_u8 turn it into the frame-size 0..255 map.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/cnn/cnn_f32.h"
#include "kernels/common/status.h"

namespace attslam::kernels::cnn {

inline constexpr float kBgrMean[3] = {103.939f, 116.779f, 123.68f};
inline constexpr int kNumConvs = 27;  // 13 encoder + 13 decoder 3x3 + the final 1x1
inline constexpr int kNumEncoderConvs = 13;
inline constexpr int kEmaConv = 13;  // the first decoder conv

struct NetworkConfig {
  int height = 192, width = 256;  // network input; multiples of 16 (four 2x pools)
  float width_multiplier = 1.0f;  // channels c -> max(1, round(c m)); 0.25 is the lite variant
  int max_displacement = 2;       // correlation search radius at 1/16 resolution
  // Returns an error naming the field.
  Status Validate() const;
};

// One step of the graph. Convs are numbered 0..26 in order.
struct GraphOp {
  enum Kind { kConv, kMaxPool, kUpsample } kind = kConv;
  int conv = -1;  // index for kConv
};

struct ConvSpec {
  int k = 3, cin = 0, cout = 0;
  bool relu = true;  // false for the EMA conv (ReLU after the EMA) and the final 1x1 (sigmoid)
};

// The 27 conv shapes for `config` and the op sequence (the end of the encoder is the op after conv 12).
std::vector<ConvSpec> ConvSpecs(const NetworkConfig& config);
std::vector<GraphOp> GraphOps();
// Multiply-accumulates of one frame (convs only).
double NetworkMacs(const NetworkConfig& config);

struct NetworkWeights {
  std::vector<ConvF32> convs;  // kNumConvs, shapes as ConvSpecs
  float alpha = 0.0f;          // EMA parameter: sigmoid(alpha) is the beta of an unchanged scene
};
// Deterministic He-initialised weights (uniform, variance 2 / fan_in) and small biases, for tests and benchmarks.
NetworkWeights RandomNetworkWeights(const NetworkConfig& config, std::uint32_t seed);

// max |activation| of every conv output (post-ReLU where the conv has one; for the EMA conv, after the EMA and
// ReLU), accumulated over the frames it has seen: the calibration input of the int8 network.
struct ActivationRanges {
  std::vector<float> max_out = std::vector<float>(kNumConvs, 0.0f);
  float max_ema_pre = 0.0f;  // max |x_t| and |S_t| at the EMA (pre-activation)
};

class NetworkF32 {
 public:
  // config must be valid (Validate); weights must match ConvSpecs(config).
  NetworkF32(const NetworkConfig& config, NetworkWeights weights);

  // One frame: bgr is height x width x 3 u8. Returns the sigmoid map (height x width x 1), owned by the network.
  // If ranges is given, the activation maxima of this frame are folded in.
  const TensorF32& Forward(const std::uint8_t* bgr, ActivationRanges* ranges = nullptr);
  void Reset() { has_prev_ = false; }

  float last_lambda() const { return lambda_; }
  float last_beta() const { return beta_; }
  const TensorF32& encoder_output() const { return enc_[cur_]; }
  const TensorF32& ema_state() const { return state_; }
  const NetworkConfig& config() const { return config_; }
  const NetworkWeights& weights() const { return weights_; }

 private:
  NetworkConfig config_;
  NetworkWeights weights_;
  std::vector<ConvSpec> specs_;
  std::vector<GraphOp> ops_;
  TensorF32 a_, b_;   // ping-pong activations
  TensorF32 enc_[2];  // encoder outputs of frames t and t-1
  int cur_ = 0;
  TensorF32 state_;  // EMA state S
  bool has_prev_ = false;
  float lambda_ = 0.0f, beta_ = 1.0f;
};

}  // namespace attslam::kernels::cnn
