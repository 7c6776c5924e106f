// One image's features as the SLAM stages use them: ORB keypoints and descriptors from kernels/orb, their
// undistorted positions, and a grid over the undistorted image for radius search.
//
// The grid follows ORB-SLAM's (64 x 48 cells over the undistorted image bounds). It is stored as compressed rows:
// cell c holds indices cell_index[cell_start[c] .. cell_start[c + 1]), so building it never allocates once the
// vectors have grown to a frame's size. A FrameFeatures is filled in place by FeatureExtractor and copied once
// when its frame becomes a keyframe; after that the copy is immutable and shared.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "kernels/orb/orb_extractor.h"
#include "runtime/core/camera.h"
#include "runtime/core/options.h"

namespace attslam::frontend {

// Per-level scale of the pyramid: keypoint noise grows with the level, sigma_l = s^l px (ORB-SLAM's
// mvLevelSigma2), so the information of an observation at level l is 1 / s^(2 l).
struct ScalePyramid {
  int levels = 8;
  double scale_factor = 1.2;
  double log_scale_factor = 0.0;
  std::vector<double> scale;           // s^l
  std::vector<double> sigma2;          // s^(2 l)
  std::vector<double> inv_sigma2;      // s^(-2 l)

  static ScalePyramid Make(int levels, double scale_factor);
  // The level at which a point at `distance` whose scale-invariance range ends at `max_distance` is expected:
  // ceil(log(max_distance / distance) / log s), clamped to [0, levels - 1] (ORB-SLAM's PredictScale).
  int PredictLevel(double distance, double max_distance) const;
};

struct FeatureGrid {
  static constexpr int kCols = 64;
  static constexpr int kRows = 48;
  ImageBounds bounds;
  double inv_cell_width = 0, inv_cell_height = 0;  // cells per pixel
  std::vector<std::uint32_t> cell_start;            // kCols * kRows + 1
  std::vector<std::uint32_t> cell_index;            // keypoint indices, cell by cell

  // Cell of an undistorted pixel; false outside the bounds.
  bool CellOf(double x, double y, int* col, int* row) const;
};

struct FrameFeatures {
  std::vector<kernels::orb::Keypoint> keypoints;  // as extracted (distorted pixels, level, angle, size)
  std::vector<Eigen::Vector2d> undistorted;       // undistorted pixels, same order
  std::vector<std::uint8_t> descriptors;          // 32 bytes per keypoint
  FeatureGrid grid;

  std::size_t size() const { return keypoints.size(); }
  const std::uint8_t* descriptor(std::size_t i) const { return descriptors.data() + 32 * i; }
  int level(std::size_t i) const { return keypoints[i].level; }

  // Indices of the keypoints within `radius` (max-norm, as ORB-SLAM's GetFeaturesInArea) of (x, y) whose level is
  // in [min_level, max_level] (max_level < 0: any). Appends to *out after clearing it.
  void FeaturesInArea(double x, double y, double radius, int min_level, int max_level,
                      std::vector<int>* out) const;
};

// ORB extraction, undistortion and gridding of one image, with buffers reused from frame to frame.
class FeatureExtractor {
 public:
  // Validates the ORB options and the camera's undistorted bounds; picks the ORB kernels' ISA (ATTSLAM_ISA or
  // the best this CPU has).
  static Result<std::unique_ptr<FeatureExtractor>> Create(const OrbOptions& orb, const Camera& camera);

  // Fills *out from an 8-bit grey image of the camera's size (InvalidArgument otherwise, naming both sizes).
  Status Extract(const cv::Mat& image, FrameFeatures* out);

  const ScalePyramid& pyramid() const { return pyramid_; }
  const ImageBounds& bounds() const { return bounds_; }
  const kernels::orb::OrbStageTimings& last_timings() const { return orb_features_.timings; }
  kernels::Isa isa() const;

 private:
  FeatureExtractor(std::unique_ptr<kernels::orb::OrbExtractor> orb, const Camera& camera, ImageBounds bounds,
                   ScalePyramid pyramid);

  std::unique_ptr<kernels::orb::OrbExtractor> orb_;
  Camera camera_;
  ImageBounds bounds_;
  ScalePyramid pyramid_;
  kernels::orb::OrbFeatures orb_features_;  // the kernel's output, reused
  std::vector<std::uint32_t> cell_of_;      // per keypoint, reused while gridding
};

// Builds `grid` over `bounds` for `undistorted` (points outside the bounds are left out of every cell).
void BuildFeatureGrid(const ImageBounds& bounds, std::span<const Eigen::Vector2d> undistorted, FeatureGrid* grid,
                      std::vector<std::uint32_t>* scratch);

}  // namespace attslam::frontend
