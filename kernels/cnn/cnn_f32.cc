#include "kernels/cnn/cnn_f32.h"

#include <algorithm>
#include <cmath>

#include "kernels/common/status.h"

namespace attslam::kernels::cnn {

void f32_conv_relu(const TensorF32& in, const ConvF32& conv, bool relu, TensorF32& out) {
  ATTSLAM_CHECK(in.c == conv.cin && (conv.k == 1 || conv.k == 3));
  const int p = (conv.k - 1) / 2;
  out.Resize(in.h, in.w, conv.cout);
  for (int y = 0; y < in.h; ++y) {
    for (int x = 0; x < in.w; ++x) {
      for (int co = 0; co < conv.cout; ++co) {
        float acc = conv.bias[co];
        for (int ky = 0; ky < conv.k; ++ky) {
          const int iy = y + ky - p;
          if (iy < 0 || iy >= in.h) continue;
          for (int kx = 0; kx < conv.k; ++kx) {
            const int ix = x + kx - p;
            if (ix < 0 || ix >= in.w) continue;
            const float* a = &in.v[(static_cast<std::size_t>(iy) * in.w + ix) * in.c];
            const float* wt = &conv.w[((static_cast<std::size_t>(co) * conv.k + ky) * conv.k + kx) * conv.cin];
            for (int ci = 0; ci < conv.cin; ++ci) acc += a[ci] * wt[ci];
          }
        }
        out.at(y, x, co) = relu ? std::max(acc, 0.0f) : acc;
      }
    }
  }
}

void f32_maxpool2x2(const TensorF32& in, TensorF32& out) {
  out.Resize(in.h / 2, in.w / 2, in.c);
  for (int y = 0; y < out.h; ++y) {
    for (int x = 0; x < out.w; ++x) {
      for (int c = 0; c < in.c; ++c) {
        out.at(y, x, c) = std::max(std::max(in.at(2 * y, 2 * x, c), in.at(2 * y, 2 * x + 1, c)),
                                   std::max(in.at(2 * y + 1, 2 * x, c), in.at(2 * y + 1, 2 * x + 1, c)));
      }
    }
  }
}

void f32_upsample2x_nearest(const TensorF32& in, TensorF32& out) {
  out.Resize(in.h * 2, in.w * 2, in.c);
  for (int y = 0; y < out.h; ++y) {
    for (int x = 0; x < out.w; ++x) {
      for (int c = 0; c < in.c; ++c) out.at(y, x, c) = in.at(y / 2, x / 2, c);
    }
  }
}

void f32_sigmoid(TensorF32& t) {
  for (float& v : t.v) v = 1.0f / (1.0f + std::exp(-v));
}

void f32_correlation(const TensorF32& a, const TensorF32& b, int max_displacement, TensorF32& corr) {
  ATTSLAM_CHECK(a.h == b.h && a.w == b.w && a.c == b.c && max_displacement >= 0);
  const int d = max_displacement, n = 2 * d + 1;
  corr.Resize(a.h, a.w, n * n);
  for (int y = 0; y < a.h; ++y) {
    for (int x = 0; x < a.w; ++x) {
      for (int dy = -d; dy <= d; ++dy) {
        for (int dx = -d; dx <= d; ++dx) {
          const int by = y + dy, bx = x + dx;
          double s = 0.0;
          if (by >= 0 && by < a.h && bx >= 0 && bx < a.w) {
            for (int c = 0; c < a.c; ++c)
              s += static_cast<double>(a.at(y, x, c)) * static_cast<double>(b.at(by, bx, c));
          }
          corr.at(y, x, (dy + d) * n + (dx + d)) = static_cast<float>(s / a.c);
        }
      }
    }
  }
}

namespace {
double Energy(const TensorF32& t, int y, int x) {
  double s = 0.0;
  for (int c = 0; c < t.c; ++c) s += static_cast<double>(t.at(y, x, c)) * static_cast<double>(t.at(y, x, c));
  return s / t.c;
}
}  // namespace

float f32_similarity_lambda(const TensorF32& a, const TensorF32& b, int max_displacement) {
  ATTSLAM_CHECK(a.h == b.h && a.w == b.w && a.c == b.c && max_displacement >= 0);
  // corr(p, d) of f32_correlation, computed in place: no correlation volume is allocated per frame.
  const int d = max_displacement;
  double num = 0.0, den = 0.0, energy_b = 0.0;
  for (int y = 0; y < a.h; ++y) {
    for (int x = 0; x < a.w; ++x) {
      energy_b += Energy(b, y, x);
      const double ea = Energy(a, y, x);
      if (ea <= 0.0) continue;
      double m = 0.0;
      for (int dy = -d; dy <= d; ++dy) {
        for (int dx = -d; dx <= d; ++dx) {
          const int by = y + dy, bx = x + dx;
          if (by < 0 || by >= a.h || bx < 0 || bx >= a.w) continue;
          const double eb = Energy(b, by, bx);
          if (eb <= 0.0) continue;
          double corr = 0.0;
          for (int c = 0; c < a.c; ++c)
            corr += static_cast<double>(a.at(y, x, c)) * static_cast<double>(b.at(by, bx, c));
          m = std::max(m, corr / a.c / std::sqrt(ea * eb));
        }
      }
      num += ea * std::min(m, 1.0);
      den += ea;
    }
  }
  if (den <= 0.0) return energy_b <= 0.0 ? 1.0f : 0.0f;
  return static_cast<float>(std::clamp(num / den, 0.0, 1.0));
}

float AdaptiveEmaBeta(float lambda, float alpha) {
  const float s = 1.0f / (1.0f + std::exp(-alpha));
  return 1.0f - lambda * (1.0f - s);
}

void f32_ema(const float* x, float beta, std::size_t n, float* state) {
  for (std::size_t i = 0; i < n; ++i) state[i] = beta * x[i] + (1.0f - beta) * state[i];
}

void f32_resize_bilinear(const TensorF32& in, int out_h, int out_w, TensorF32& out) {
  ATTSLAM_CHECK(in.c == 1 && in.h > 0 && in.w > 0);
  out.Resize(out_h, out_w, 1);
  const float sy = static_cast<float>(in.h) / out_h, sx = static_cast<float>(in.w) / out_w;
  for (int y = 0; y < out_h; ++y) {
    const float fy = std::clamp((y + 0.5f) * sy - 0.5f, 0.0f, static_cast<float>(in.h - 1));
    const int y0 = static_cast<int>(fy), y1 = std::min(y0 + 1, in.h - 1);
    const float wy = fy - y0;
    for (int x = 0; x < out_w; ++x) {
      const float fx = std::clamp((x + 0.5f) * sx - 0.5f, 0.0f, static_cast<float>(in.w - 1));
      const int x0 = static_cast<int>(fx), x1 = std::min(x0 + 1, in.w - 1);
      const float wx = fx - x0;
      const float top = in.at(y0, x0, 0) * (1 - wx) + in.at(y0, x1, 0) * wx;
      const float bot = in.at(y1, x0, 0) * (1 - wx) + in.at(y1, x1, 0) * wx;
      out.at(y, x, 0) = top * (1 - wy) + bot * wy;
    }
  }
}

void f32_minmax_to_u8(const TensorF32& in, std::uint8_t* out) {
  ATTSLAM_CHECK(in.c == 1);
  if (in.v.empty()) return;
  const auto [lo, hi] = std::minmax_element(in.v.begin(), in.v.end());
  const float mn = *lo, range = *hi - *lo;
  for (std::size_t i = 0; i < in.v.size(); ++i) {
    out[i] = range > 0.0f ? static_cast<std::uint8_t>(std::lround(255.0f * (in.v[i] - mn) / range)) : 0;
  }
}

}  // namespace attslam::kernels::cnn
