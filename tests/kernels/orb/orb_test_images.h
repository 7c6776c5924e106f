// Synthetic test images for the ORB kernel tests: no files, no OpenCV, so they run under qemu too.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/orb/orb_extractor.h"

namespace attslam::kernels::orb::testing {

// An owned 8-bit image with a row stride larger than its width (so kernels that confuse the two fail).
struct TestImage {
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;
  std::vector<std::uint8_t> pixels;

  std::uint8_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y * stride + x)]; }
  ImageView view() const { return {pixels.data(), width, height, stride}; }
};

// Uniform noise: every pixel independent (many FAST corners, no flat areas).
inline TestImage NoiseImage(int width, int height, unsigned seed, int pad = 13) {
  TestImage im{width, height, width + pad, {}};
  im.pixels.resize(static_cast<std::size_t>(im.stride * height));
  std::mt19937 rng(seed);
  for (auto& p : im.pixels) p = static_cast<std::uint8_t>(rng() & 0xff);
  return im;
}

// A scene-like image: overlapping rectangles and discs of random grey on a gradient, with mild noise. It has flat
// areas (FAST rejects whole blocks), edges and corners of every contrast, so every branch of the kernels runs.
inline TestImage SceneImage(int width, int height, unsigned seed, int pad = 7) {
  TestImage im{width, height, width + pad, {}};
  im.pixels.resize(static_cast<std::size_t>(im.stride * height));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<double> f(static_cast<std::size_t>(width * height));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) f[static_cast<std::size_t>(y * width + x)] = 60.0 + 80.0 * x / width;
  }
  const int shapes = std::max(8, width * height / 900);
  for (int s = 0; s < shapes; ++s) {
    const double cx = uni(rng) * width, cy = uni(rng) * height;
    const double rx = 3 + uni(rng) * width / 8, ry = 3 + uni(rng) * height / 8;
    const double grey = uni(rng) * 255.0;
    const bool disc = (rng() & 1) != 0;
    for (int y = std::max(0, static_cast<int>(cy - ry)); y < std::min(height, static_cast<int>(cy + ry) + 1); ++y) {
      for (int x = std::max(0, static_cast<int>(cx - rx)); x < std::min(width, static_cast<int>(cx + rx) + 1); ++x) {
        const double dx = (x - cx) / rx, dy = (y - cy) / ry;
        if (!disc || dx * dx + dy * dy <= 1.0) f[static_cast<std::size_t>(y * width + x)] = grey;
      }
    }
  }
  std::normal_distribution<double> noise(0.0, 2.0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double v = f[static_cast<std::size_t>(y * width + x)] + noise(rng);
      im.at(x, y) = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return im;
}

}  // namespace attslam::kernels::orb::testing
