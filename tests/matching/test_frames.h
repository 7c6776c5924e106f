// Hand-built FrameFeatures for the matcher tests: keypoints with levels and angles, undistorted = distorted
// positions, seeded random descriptors and copies with a known number of flipped bits, gridded over 752 x 480.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "kernels/common/isa.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/matching/matcher.h"

namespace attslam::matching::test_frames {

using Descriptor = std::array<std::uint8_t, 32>;
inline constexpr ImageBounds kBounds{0.0, 752.0, 0.0, 480.0};

inline Descriptor RandomDescriptor(std::mt19937& rng) {
  std::uniform_int_distribution<int> byte(0, 255);
  Descriptor d;
  for (std::uint8_t& b : d) b = static_cast<std::uint8_t>(byte(rng));
  return d;
}

// d with exactly `bits` distinct bits flipped.
inline Descriptor FlipBits(Descriptor d, int bits, std::mt19937& rng) {
  std::array<int, 256> order;
  std::iota(order.begin(), order.end(), 0);
  for (int i = 0; i < bits; ++i) {
    std::swap(order[i], order[std::uniform_int_distribution<int>(i, 255)(rng)]);
    d[order[i] / 8] ^= static_cast<std::uint8_t>(1u << (order[i] % 8));
  }
  return d;
}

inline int HammingRef(const Descriptor& a, const Descriptor& b) {
  int n = 0;
  for (int i = 0; i < 32; ++i) n += std::popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return n;
}

inline Descriptor DescriptorOf(const frontend::FrameFeatures& f, int i) {
  Descriptor d;
  std::copy(f.descriptor(i), f.descriptor(i) + 32, d.begin());
  return d;
}

inline float WrapDegrees(double a) {
  return static_cast<float>(std::fmod(std::fmod(a, 360.0) + 360.0, 360.0));
}

inline int AddKeypoint(frontend::FrameFeatures* f, const Eigen::Vector2d& uv, int level, float angle,
                       const Descriptor& d) {
  kernels::orb::Keypoint kp;
  kp.x = static_cast<float>(uv.x());
  kp.y = static_cast<float>(uv.y());
  kp.level = level;
  kp.angle = angle;
  kp.size = static_cast<float>(31.0 * std::pow(1.2, level));
  f->keypoints.push_back(kp);
  f->undistorted.push_back(uv);
  f->descriptors.insert(f->descriptors.end(), d.begin(), d.end());
  return static_cast<int>(f->size()) - 1;
}

inline void BuildGrid(frontend::FrameFeatures* f) {
  std::vector<std::uint32_t> scratch;
  frontend::BuildFeatureGrid(kBounds, f->undistorted, &f->grid, &scratch);
}

inline Matcher MakeMatcher(kernels::Isa isa = kernels::BestIsa()) {
  return Matcher(kernels::orb::SelectHammingKernels(isa));
}

}  // namespace attslam::matching::test_frames
