// Deterministic inputs for the CNN tests: random tensors and smooth, slowly moving BGR clips.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/cnn/cnn_f32.h"

namespace attslam::kernels::cnn::testing {

inline TensorF32 RandomTensor(int h, int w, int c, unsigned seed, float lo = -1.0f, float hi = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  TensorF32 t;
  t.Resize(h, w, c);
  for (float& v : t.v) v = u(rng);
  return t;
}

// A smooth BGR image: sinusoids plus two Gaussian blobs, shifted by `frame` pixels (a slowly panning camera).
inline std::vector<std::uint8_t> SmoothFrame(int h, int w, int frame, unsigned seed = 1) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(h) * w * 3);
  const float ph = 0.37f * static_cast<float>(seed);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float xs = static_cast<float>(x + frame), ys = static_cast<float>(y) + 0.5f * static_cast<float>(frame);
      const float b1 =
          std::exp(-((xs - 0.3f * w) * (xs - 0.3f * w) + (ys - 0.4f * h) * (ys - 0.4f * h)) / (0.02f * w * w));
      const float b2 =
          std::exp(-((xs - 0.7f * w) * (xs - 0.7f * w) + (ys - 0.6f * h) * (ys - 0.6f * h)) / (0.01f * w * w));
      for (int c = 0; c < 3; ++c) {
        const float v = 128.0f + 50.0f * std::sin(0.11f * xs + 0.7f * c + ph) * std::cos(0.09f * ys - 0.3f * c) +
                        90.0f * b1 - 70.0f * b2 * (c == 1 ? -1.0f : 1.0f);
        img[(static_cast<std::size_t>(y) * w + x) * 3 + c] =
            static_cast<std::uint8_t>(std::lround(std::fmin(255.0f, std::fmax(0.0f, v))));
      }
    }
  }
  return img;
}

inline double CorrelationCoefficient(const std::vector<float>& a, const std::vector<float>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += static_cast<double>(a[i]), mb += static_cast<double>(b[i]);
  ma /= static_cast<double>(a.size()), mb /= static_cast<double>(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double da = static_cast<double>(a[i]) - ma, db = static_cast<double>(b[i]) - mb;
    sab += da * db, saa += da * da, sbb += db * db;
  }
  return sab / std::sqrt(saa * sbb);
}

}  // namespace attslam::kernels::cnn::testing
