#include "kernels/cnn/salnavnet_q8.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>

namespace attslam::kernels::cnn {

Result<QuantizedWeights> QuantizeNetwork(const NetworkConfig& config, const NetworkWeights& weights,
                                         const ActivationRanges& ranges) {
  ATTSLAM_RETURN_IF_ERROR(config.Validate());
  const auto specs = ConvSpecs(config);
  if (weights.convs.size() != specs.size() || ranges.max_out.size() != specs.size()) {
    return Status::InvalidArgument("QuantizeNetwork: expected " + std::to_string(specs.size()) +
                                   " convs and ranges, found " + std::to_string(weights.convs.size()) + " and " +
                                   std::to_string(ranges.max_out.size()));
  }
  QuantizedWeights q;
  q.alpha = weights.alpha;
  float s_in = 1.0f;  // conv 0 reads raw pixels
  for (int i = 0; i < kNumConvs; ++i) {
    const ConvF32& f = weights.convs[i];
    const bool u8_out = i != kEmaConv && i != kNumConvs - 1;
    const float range = ranges.max_out[i];
    if (i != kNumConvs - 1 && !(range > 0.0f && std::isfinite(range))) {
      return Status::InvalidArgument("ActivationRanges.max_out[" + std::to_string(i) +
                                     "]: expected a positive finite range, found " + std::to_string(range));
    }
    const float s_out = u8_out ? range / 255.0f : 0.0f;
    const int taps = f.k * f.k, n = taps * f.cin;
    QConvWeights qc;
    qc.k = f.k, qc.cin = f.cin, qc.cout = f.cout;
    qc.w.assign(f.w.size(), 0);  // assign, not resize: GCC 12 reports a false -Wnull-dereference for resize
    qc.bias.assign(f.cout, 0);
    std::vector<float> acc_scale(f.cout);
    for (int co = 0; co < f.cout; ++co) {
      float m = 0.0f;
      for (int j = 0; j < n; ++j) m = std::max(m, std::fabs(f.w[static_cast<std::size_t>(co) * n + j]));
      const float s_w = m > 0.0f ? m / 127.0f : 1.0f;
      double mean_term = 0.0;
      for (int j = 0; j < n; ++j) {
        const long v = std::lround(f.w[static_cast<std::size_t>(co) * n + j] / s_w);
        qc.w[static_cast<std::size_t>(co) * n + j] = static_cast<std::int8_t>(std::clamp(v, -127l, 127l));
        if (i == 0) mean_term += qc.w[static_cast<std::size_t>(co) * n + j] * static_cast<double>(kBgrMean[j % f.cin]);
      }
      acc_scale[co] = s_in * s_w;
      const double b = static_cast<double>(f.bias[co] / acc_scale[co]) - mean_term;
      qc.bias[co] = static_cast<std::int32_t>(std::llround(b));
      if (u8_out) qc.requant.push_back(MakeRequant(static_cast<double>(acc_scale[co]) / static_cast<double>(s_out)));
    }
    q.convs.push_back(std::move(qc));
    q.acc_scale.push_back(std::move(acc_scale));
    q.out_scale.push_back(s_out);
    s_in = i == kEmaConv ? range / 255.0f : s_out;
  }
  q.out_scale[kEmaConv] = ranges.max_out[kEmaConv] / 255.0f;
  return q;
}

void NetworkQ8::Padded::Shape(int nh, int nw, int nc) {
  h = nh, w = nw, c = nc;
  const std::size_t rs = row_stride(), need = rs * (nh + 2);
  ATTSLAM_CHECK(need <= buf.size());
  std::memset(buf.data(), 0, rs);
  std::memset(buf.data() + rs * (nh + 1), 0, rs);
  for (int y = 1; y <= nh; ++y) {
    std::memset(buf.data() + rs * y, 0, nc);
    std::memset(buf.data() + rs * y + static_cast<std::size_t>(nw + 1) * nc, 0, nc);
  }
}

NetworkQ8::NetworkQ8(const NetworkConfig& config, const QuantizedWeights& weights, QVariant variant)
    : config_(config),
      variant_(variant),
      conv_fn_(SelectQConv(variant)),
      qops_(SelectQOps(variant)),
      specs_(ConvSpecs(config)),
      ops_(GraphOps()),
      acc_scale_(weights.acc_scale),
      out_scale_(weights.out_scale),
      alpha_(weights.alpha) {
  ATTSLAM_CHECK(config_.Validate().ok() && weights.convs.size() == specs_.size());
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const QConvWeights& w = weights.convs[i];
    ATTSLAM_CHECK(w.k == specs_[i].k && w.cin == specs_[i].cin && w.cout == specs_[i].cout);
    ATTSLAM_CHECK(weights.acc_scale[i].size() == static_cast<std::size_t>(w.cout));
  }
  for (const QConvWeights& w : weights.convs) packed_.push_back(PackConv(w, variant));
  // Largest padded activation over the graph.
  std::size_t max_bytes = 0, max_acc = static_cast<std::size_t>(config.height) * config.width;
  int h = config.height, w = config.width, c = 4;
  for (const GraphOp& op : ops_) {
    if (op.kind == GraphOp::kMaxPool) h /= 2, w /= 2;
    if (op.kind == GraphOp::kUpsample) h *= 2, w *= 2;
    if (op.kind == GraphOp::kConv) c = RoundUp(specs_[op.conv].cout, 4);
    max_bytes = std::max(max_bytes, static_cast<std::size_t>(h + 2) * (w + 2) * c);
    if (op.kind == GraphOp::kConv && op.conv == kEmaConv) {
      max_acc = std::max(max_acc, static_cast<std::size_t>(h) * w * specs_[op.conv].cout);
      state_.assign(static_cast<std::size_t>(h) * w * specs_[op.conv].cout, 0.0f);
    }
    if (op.kind == GraphOp::kConv && op.conv == kNumEncoderConvs - 1) {
      for (auto& e : enc_) e.assign(static_cast<std::size_t>(h) * w * specs_[op.conv].cout, 0);
    }
  }
  input_.buf.assign(static_cast<std::size_t>(config.height + 2) * (config.width + 2) * 4, 0);
  a_.buf.assign(max_bytes, 0);
  b_.buf.assign(max_bytes, 0);
  acc_.assign(max_acc, 0);
  out_.Resize(config.height, config.width, 1);
  // The input border holds round(mean) so that border taps see ~0 after the folded mean subtraction.
  input_.h = config.height, input_.w = config.width, input_.c = 4;
  const std::size_t rs = input_.row_stride();
  for (int y = 0; y < config.height + 2; ++y) {
    for (int x = 0; x < config.width + 2; ++x) {
      for (int ch = 0; ch < 3; ++ch)
        input_.buf[y * rs + x * 4 + ch] = static_cast<std::uint8_t>(std::lround(kBgrMean[ch]));
    }
  }
}

const TensorF32& NetworkQ8::Forward(const std::uint8_t* bgr) {
  const int H = config_.height, W = config_.width;
  for (int y = 0; y < H; ++y) {
    std::uint8_t* row = input_.interior() + y * input_.row_stride();
    for (int x = 0; x < W; ++x) std::memcpy(row + 4 * x, bgr + (static_cast<std::size_t>(y) * W + x) * 3, 3);
  }
  Padded* src = &input_;
  Padded* dst = &a_;
  for (const GraphOp& op : ops_) {
    if (op.kind == GraphOp::kMaxPool) {
      dst->Shape(src->h / 2, src->w / 2, src->c);
      qops_.maxpool2x2(src->interior(), src->row_stride(), src->c, src->h, src->w, src->c, dst->interior(),
                       dst->row_stride(), dst->c);
    } else if (op.kind == GraphOp::kUpsample) {
      dst->Shape(src->h * 2, src->w * 2, src->c);
      qops_.upsample2x(src->interior(), src->row_stride(), src->c, src->h, src->w, src->c, dst->interior(),
                       dst->row_stride(), dst->c);
    } else {
      const ConvSpec& s = specs_[op.conv];
      const PackedConv& pw = packed_[op.conv];
      QConvArgs args;
      args.in = s.k == 3 ? src->buf.data() : src->interior();
      args.in_row_stride = src->row_stride();
      args.in_pixel_stride = src->c;
      args.out_h = src->h, args.out_w = src->w;
      if (op.conv == kEmaConv || op.conv == kNumConvs - 1) {
        args.out_i32 = acc_.data();
        args.out_row_stride = static_cast<std::size_t>(src->w) * s.cout;
        args.out_pixel_stride = s.cout;
        conv_fn_(args, pw);
        if (op.conv == kNumConvs - 1) {
          const float sc = acc_scale_[op.conv][0];
          for (std::size_t i = 0; i < out_.v.size(); ++i) {
            out_.v[i] = 1.0f / (1.0f + std::exp(-static_cast<float>(acc_[i]) * sc));
          }
          return out_;
        }
        const int cur = cur_;
        lambda_ = has_prev_ ? qops_.similarity_lambda(enc_[cur].data(), enc_[1 - cur].data(), src->h, src->w,
                                                      specs_[kNumEncoderConvs - 1].cout, config_.max_displacement)
                            : 0.0f;
        beta_ = AdaptiveEmaBeta(lambda_, alpha_);
        has_prev_ = true;
        dst->Shape(src->h, src->w, RoundUp(s.cout, 4));
        qops_.ema_relu(acc_.data(), acc_scale_[op.conv].data(), src->h, src->w, s.cout, beta_,
                       1.0f / out_scale_[op.conv], state_.data(), dst->interior(), dst->row_stride(), dst->c);
      } else {
        dst->Shape(src->h, src->w, RoundUp(s.cout, 4));
        args.out_u8 = dst->interior();
        args.out_row_stride = dst->row_stride();
        args.out_pixel_stride = dst->c;
        conv_fn_(args, pw);
      }
      if (op.conv == kNumEncoderConvs - 1) {
        cur_ = 1 - cur_;
        for (int y = 0; y < dst->h; ++y) {
          for (int x = 0; x < dst->w; ++x) {
            std::memcpy(enc_[cur_].data() + (static_cast<std::size_t>(y) * dst->w + x) * s.cout,
                        dst->interior() + y * dst->row_stride() + x * dst->c, s.cout);
          }
        }
      }
    }
    src = dst;
    dst = dst == &a_ ? &b_ : &a_;
  }
  return out_;
}

}  // namespace attslam::kernels::cnn
