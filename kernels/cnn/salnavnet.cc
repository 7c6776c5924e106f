#include "kernels/cnn/salnavnet.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace attslam::kernels::cnn {

Status NetworkConfig::Validate() const {
  if (height < 16 || height % 16 != 0) {
    return Status::InvalidArgument("NetworkConfig.height: expected a positive multiple of 16, found " +
                                   std::to_string(height));
  }
  if (width < 16 || width % 16 != 0) {
    return Status::InvalidArgument("NetworkConfig.width: expected a positive multiple of 16, found " +
                                   std::to_string(width));
  }
  if (!(width_multiplier > 0.0f && width_multiplier <= 4.0f)) {
    return Status::InvalidArgument("NetworkConfig.width_multiplier: expected (0, 4], found " +
                                   std::to_string(width_multiplier));
  }
  if (max_displacement < 0 || max_displacement > 8) {
    return Status::InvalidArgument("NetworkConfig.max_displacement: expected 0..8, found " +
                                   std::to_string(max_displacement));
  }
  return Status::Ok();
}

std::vector<ConvSpec> ConvSpecs(const NetworkConfig& config) {
  static constexpr int kWidths[kNumConvs] = {64,  64,  128, 128, 256, 256, 256, 512, 512, 512, 512, 512, 512,  // enc
                                             512, 512, 512, 512, 512, 512, 256, 256, 256, 128, 128, 64,  64,   // dec
                                             1};
  auto scaled = [&](int c) { return std::max(1, static_cast<int>(std::lround(c * config.width_multiplier))); };
  std::vector<ConvSpec> specs(kNumConvs);
  int cin = 3;
  for (int i = 0; i < kNumConvs; ++i) {
    specs[i].cin = cin;
    specs[i].cout = i == kNumConvs - 1 ? 1 : scaled(kWidths[i]);
    specs[i].k = i == kNumConvs - 1 ? 1 : 3;
    specs[i].relu = i != kEmaConv && i != kNumConvs - 1;
    cin = specs[i].cout;
  }
  return specs;
}

std::vector<GraphOp> GraphOps() {
  std::vector<GraphOp> ops;
  auto conv = [&](int i) { ops.push_back({GraphOp::kConv, i}); };
  auto pool = [&] { ops.push_back({GraphOp::kMaxPool, -1}); };
  auto up = [&] { ops.push_back({GraphOp::kUpsample, -1}); };
  conv(0), conv(1), pool(), conv(2), conv(3), pool(), conv(4), conv(5), conv(6), pool();
  conv(7), conv(8), conv(9), pool(), conv(10), conv(11), conv(12);
  conv(13), conv(14), conv(15), up(), conv(16), conv(17), conv(18), up(), conv(19), conv(20), conv(21), up();
  conv(22), conv(23), up(), conv(24), conv(25), conv(26);
  return ops;
}

double NetworkMacs(const NetworkConfig& config) {
  const auto specs = ConvSpecs(config);
  double macs = 0.0;
  int h = config.height, w = config.width;
  for (const GraphOp& op : GraphOps()) {
    if (op.kind == GraphOp::kMaxPool) h /= 2, w /= 2;
    if (op.kind == GraphOp::kUpsample) h *= 2, w *= 2;
    if (op.kind != GraphOp::kConv) continue;
    const ConvSpec& s = specs[op.conv];
    macs += static_cast<double>(h) * w * s.cout * s.k * s.k * s.cin;
  }
  return macs;
}

NetworkWeights RandomNetworkWeights(const NetworkConfig& config, std::uint32_t seed) {
  // SplitMix-style generator: the same weights on every platform and standard library.
  std::uint64_t state = 0x9e3779b97f4a7c15ull ^ seed;
  auto uniform = [&] {  // [-1, 1)
    state += 0x9e3779b97f4a7c15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<float>(static_cast<double>(z >> 11) / 9007199254740992.0 * 2.0 - 1.0);
  };
  NetworkWeights nw;
  for (const ConvSpec& s : ConvSpecs(config)) {
    ConvF32 c;
    c.k = s.k, c.cin = s.cin, c.cout = s.cout;
    const float fan_in = static_cast<float>(s.k * s.k * s.cin);
    const float bound = std::sqrt(6.0f / fan_in);  // uniform(-b, b) has variance b^2/3 = 2/fan_in
    c.w.resize(static_cast<std::size_t>(s.cout) * s.k * s.k * s.cin);
    for (float& v : c.w) v = bound * uniform();
    c.bias.resize(s.cout);
    for (float& v : c.bias) v = 0.05f * uniform();
    nw.convs.push_back(std::move(c));
  }
  nw.alpha = -2.0f;  // sigmoid(-2) = 0.119, near SalEMA's reported beta of 0.1
  return nw;
}

NetworkF32::NetworkF32(const NetworkConfig& config, NetworkWeights weights)
    : config_(config), weights_(std::move(weights)), specs_(ConvSpecs(config_)), ops_(GraphOps()) {
  ATTSLAM_CHECK(config_.Validate().ok());
  const auto& specs = specs_;
  ATTSLAM_CHECK(weights_.convs.size() == specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    ATTSLAM_CHECK(weights_.convs[i].cin == specs[i].cin && weights_.convs[i].cout == specs[i].cout &&
                  weights_.convs[i].k == specs[i].k);
  }
}

const TensorF32& NetworkF32::Forward(const std::uint8_t* bgr, ActivationRanges* ranges) {
  a_.Resize(config_.height, config_.width, 3);
  for (std::size_t i = 0; i < a_.v.size(); ++i) a_.v[i] = static_cast<float>(bgr[i]) - kBgrMean[i % 3];
  const auto& specs = specs_;
  auto track = [](float& m, const TensorF32& t) {
    for (float v : t.v) m = std::max(m, std::fabs(v));
  };
  for (const GraphOp& op : ops_) {
    if (op.kind == GraphOp::kMaxPool) {
      f32_maxpool2x2(a_, b_);
    } else if (op.kind == GraphOp::kUpsample) {
      f32_upsample2x_nearest(a_, b_);
    } else {
      f32_conv_relu(a_, weights_.convs[op.conv], specs[op.conv].relu, b_);
      if (op.conv == kEmaConv) {
        // lambda from the correlation of this frame's and the previous frame's encoder outputs (enc_[cur_]).
        lambda_ = has_prev_ ? f32_similarity_lambda(enc_[cur_], enc_[1 - cur_], config_.max_displacement) : 0.0f;
        beta_ = AdaptiveEmaBeta(lambda_, weights_.alpha);
        if (!has_prev_) state_ = b_;  // beta = 1: S_1 = x_1
        f32_ema(b_.v.data(), beta_, b_.v.size(), state_.v.data());
        has_prev_ = true;
        if (ranges != nullptr) track(ranges->max_ema_pre, b_), track(ranges->max_ema_pre, state_);
        for (std::size_t i = 0; i < b_.v.size(); ++i) b_.v[i] = std::max(state_.v[i], 0.0f);
      }
      if (ranges != nullptr) track(ranges->max_out[op.conv], b_);
      if (op.conv == kNumEncoderConvs - 1) {
        cur_ = 1 - cur_;
        enc_[cur_] = b_;
      }
    }
    std::swap(a_, b_);
  }
  f32_sigmoid(a_);
  return a_;
}

}  // namespace attslam::kernels::cnn
