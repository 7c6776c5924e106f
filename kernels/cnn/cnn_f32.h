// fp32 reference layers of SalEMA / SalNavNet: plain, readable C++ for golden tests and int8 calibration.
//
// Layout: activations are HWC (channel fastest), unpadded; a 3x3 conv pads with zeros (pad 1, stride 1).
// Conv weights are [cout][k][k][cin] (k = 1 or 3), bias [cout].
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace attslam::kernels::cnn {

struct TensorF32 {
  int h = 0, w = 0, c = 0;
  std::vector<float> v;  // h * w * c, HWC

  void Resize(int nh, int nw, int nc) {
    h = nh, w = nw, c = nc;
    v.resize(static_cast<std::size_t>(nh) * nw * nc);  // no reallocation once warmed up at a fixed size
  }
  float& at(int y, int x, int ch) { return v[(static_cast<std::size_t>(y) * w + x) * c + ch]; }
  float at(int y, int x, int ch) const { return v[(static_cast<std::size_t>(y) * w + x) * c + ch]; }
};

struct ConvF32 {
  int k = 3, cin = 0, cout = 0;
  std::vector<float> w;     // [cout][k][k][cin]
  std::vector<float> bias;  // [cout]
  float weight(int co, int ky, int kx, int ci) const {
    return w[((static_cast<std::size_t>(co) * k + ky) * k + kx) * cin + ci];
  }
};

// out(y,x,co) = [relu] (bias[co] + sum_{ky,kx,ci} w[co][ky][kx][ci] in(y+ky-p, x+kx-p, ci)), p = (k-1)/2, zeros
// outside.
void f32_conv_relu(const TensorF32& in, const ConvF32& conv, bool relu, TensorF32& out);
// 2x2 max-pool, stride 2; odd trailing rows/columns are dropped (floor), as PyTorch's MaxPool2d(2, 2).
void f32_maxpool2x2(const TensorF32& in, TensorF32& out);
// Nearest-neighbour 2x upsampling: out(y,x) = in(y/2, x/2).
void f32_upsample2x_nearest(const TensorF32& in, TensorF32& out);
// In place: v = 1 / (1 + exp(-v)).
void f32_sigmoid(TensorF32& t);

// FlowNet correlation with kernel 1 and max displacement d, normalised by the channel count:
//   corr(y, x, (dy + d)(2d + 1) + (dx + d)) = (1/C) sum_c a(y,x,c) b(y+dy, x+dx, c),   zero where (y+dy, x+dx) is
//   outside.
void f32_correlation(const TensorF32& a, const TensorF32& b, int max_displacement, TensorF32& corr);

// Frame similarity lambda in [0, 1] (1 = unchanged) from post-ReLU features a = f_t, b = f_{t-1} (both >= 0):
//   e_a(p) = (1/C) sum_c a(p,c)^2,  e_b likewise,
//   m(p)   = max_{|dy|,|dx| <= d} corr(p, d) / sqrt(e_a(p) e_b(p + d))     (a cosine, 0 where the denominator is 0)
//   lambda = sum_p e_a(p) m(p) / sum_p e_a(p)                               (1 when sum_p e_a(p) = 0 and b == a)
// Cauchy-Schwarz and non-negative features give m in [0, 1], and m = 1 at d = 0 when a == b, so lambda = 1 for an
// unchanged frame. Positions with no energy in frame t carry no weight. If frame t has no energy at all, lambda is
// 1 when frame t-1 has none either and 0 otherwise.
float f32_similarity_lambda(const TensorF32& a, const TensorF32& b, int max_displacement);

// Adaptive EMA of SalNavNet (SalEMA's EMA with its mixing driven by lambda):
//   beta = 1 - lambda (1 - sigmoid(alpha)),   S_t = beta x_t + (1 - beta) S_{t-1}.
// lambda = 1 (unchanged) gives SalEMA's fixed beta = sigmoid(alpha); lambda = 0 (a cut) gives S_t = x_t.
float AdaptiveEmaBeta(float lambda, float alpha);
// state = beta x + (1 - beta) state, elementwise.
void f32_ema(const float* x, float beta, std::size_t n, float* state);

// Bilinear resize (pixel-centre convention, clamped at the borders) of a 1-channel map, for the frame-size output.
void f32_resize_bilinear(const TensorF32& in, int out_h, int out_w, TensorF32& out);
// Min-max normalisation of a 1-channel map to 0..255: round(255 (v - min) / (max - min)); all zeros if max == min.
void f32_minmax_to_u8(const TensorF32& in, std::uint8_t* out);

}  // namespace attslam::kernels::cnn
