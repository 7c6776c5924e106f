// Synthetic BA problems with exact ground truth, for tests and benchmarks: a short keyframe trajectory looking
// at a field of points, EuRoC-like pinhole intrinsics (752 x 480), ORB octaves (scale 1.2, 8 levels) with their
// information 1/sigma^2 and pixel noise sigma, saliency weights, optional corrupted observations.
// Deterministic for a given seed (std::mt19937_64 and hand-written distributions).
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/ba/problem.h"

namespace attslam::kernels::ba {

struct SyntheticOptions {
  CameraModel model = CameraModel::kPinhole;  // kBal: the same scene as Snavely cameras (looking down -z)
  int num_free_cameras = 10;
  int num_fixed_cameras = 5;  // the first cameras of the trajectory, at their true poses
  int num_points = 2000;
  int min_views = 2;  // each point is seen from a window of min_views .. max_views consecutive cameras
  int max_views = 10;
  double baseline = 0.12;  // metres between consecutive cameras
  double min_depth = 2.0, max_depth = 8.0;
  double pixel_noise = 1.0;  // standard deviation at octave 0 (scaled by 1.2^octave)
  int num_octaves = 8;
  double min_weight = 0.2;  // saliency weights uniform in [min_weight, 1]; 1 everywhere when min_weight >= 1
  double corrupted_fraction = 0.0;
  double corrupted_pixels = 25.0;   // displacement of a corrupted observation
  double rotation_noise = 0.01;     // radians, initial error of free cameras
  double translation_noise = 0.03;  // metres
  double point_noise = 0.05;        // metres, initial error of every point
  std::uint64_t seed = 1;
};

struct SyntheticProblem {
  Problem truth;                // true cameras and points; the noisy observations
  Problem initial;              // the same observations, perturbed free cameras and points
  std::vector<char> corrupted;  // per observation
};

SyntheticProblem MakeSyntheticProblem(const SyntheticOptions& options);

}  // namespace attslam::kernels::ba
