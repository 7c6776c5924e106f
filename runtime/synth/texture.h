// Mip-mapped grey textures for the synthetic renderer, from photographs or generated procedurally.
//
// A texture is a square-ish grid of texels that tiles the plane (wrap-around addressing). Sampling is trilinear:
// bilinear inside the two mip levels around the requested level of detail, blended linearly, so a distant or
// grazing surface averages its texels instead of aliasing (which would make FAST fire on noise).
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"

namespace attslam::synth {

class MipTexture {
 public:
  // `image`: 8-bit grey, width and height powers of two (at least 4). Builds the full chain by 2x2 box filtering.
  static Result<MipTexture> FromImage(const cv::Mat& image);

  int width() const { return levels_.front().cols; }
  int height() const { return levels_.front().rows; }
  int levels() const { return static_cast<int>(levels_.size()); }

  // Intensity 0..255 at texture coordinates (u, v) in texels of level 0 (wrapping), level of detail `lod`
  // (0 = finest; log2 of the texel footprint of one pixel).
  float Sample(float u, float v, float lod) const;

 private:
  float SampleLevel(int level, float u, float v) const;
  std::vector<cv::Mat> levels_;  // CV_32F, level k is 2^-k the size of level 0
};

// Corners and edges at every scale: rectangles, discs and strokes of random grey values from large (a quarter of
// the texture) down to a few texels, over multi-octave value noise. Deterministic for a seed.
cv::Mat GenerateProceduralTexture(int size, std::uint64_t seed);

// The repeated surfaces of real buildings, which is where monocular SLAM mismatches: one unit (a brick, a tile,
// a panel) drawn once, procedurally, and laid `units` times across the texture, so every unit has exact twins a
// period away along rows and columns. A faint non-periodic grain over the whole texture (a few grey levels, as dirt
// and wear) keeps the twins from being bit-identical, as in a real wall.
//   kBricks  units x 2 units rows of bricks, every other row shifted by half a brick, dark mortar joints;
//   kTiles   square tiles in a grid, light grout;
//   kPanels  wide panels (2:1) with a rivet near each corner and a dark seam.
// `units` divides `size` (a power of two), and size / units >= 16.
enum class RepeatedPattern { kBricks, kTiles, kPanels };
cv::Mat GenerateRepeatedTexture(int size, RepeatedPattern pattern, int units, std::uint64_t seed);

// A checkerboard of `squares` x `squares` squares of `square_px` texels each, black and white (geometry tests).
cv::Mat GenerateCheckerTexture(int squares, int square_px);

// Every .png/.jpg/.jpeg in `dir` (sorted by name), converted to grey, cropped to the central square and resized
// to `size` x `size` (a power of two). An unreadable folder, no image in it, or an image that does not decode is
// an error naming the path.
Result<std::vector<cv::Mat>> LoadPhotoTextures(const std::filesystem::path& dir, int size);

}  // namespace attslam::synth
