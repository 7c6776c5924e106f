// Renders 8-bit grey images of a Scene through a distorted camera model.
//
// Per pixel: the bearing of the pixel centre through the camera model (precomputed once: the distortion is
// inverted exactly, so a world point lands where Camera::Project puts it), a ray cast into the scene, and a
// trilinear texture lookup whose level of detail is the pixel's footprint on the surface in texels:
//     footprint = t * pixel_angle / sqrt(cos(incidence)) * texels_per_m,   lod = log2(footprint)
// (the geometric mean of the footprint's two axes, t a and t a / cos).
// Then the photometric chain of a real sensor: exposure gain over time, vignetting, motion blur (the mean of
// renders at sub-poses over the exposure), and Gaussian read noise. Deterministic for a seed and frame index,
// whatever the thread count.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "runtime/core/camera.h"
#include "runtime/core/lie.h"
#include "runtime/synth/scene.h"

namespace attslam::synth {

struct PhotometricOptions {
  double noise_sigma = 2.0;            // grey levels, Gaussian read noise
  double vignetting = 0.1;             // relative darkening at the image corners (0 = none)
  double brightness_amplitude = 0.15;  // relative exposure change, a slow sinusoid over time
  double brightness_period_s = 23.0;
  // Auto-exposure steps: every exposure_step_s seconds on average the exposure jumps by a factor drawn from
  // [1 / (1 + a), 1 + a] (a = exposure_step_amplitude), eased in over 0.3 s, as a camera reacts to a window or a
  // lamp coming into view. 0: none.
  double exposure_step_amplitude = 0.0;
  double exposure_step_s = 6.0;
  std::uint64_t seed = 1;

  Status Validate() const;
};

class Renderer {
 public:
  static Result<Renderer> Create(const Camera& camera, const PhotometricOptions& options);

  // Renders the scene seen from camera poses `T_w_c_samples` (one pose: no blur; several: the mean over the
  // exposure) at time `t_s` (for the brightness change) into `out` (CV_8UC1, the camera's size, reused).
  // Not thread-safe: one renderer per thread (it parallelises each frame itself).
  void Render(const Scene& scene, const std::vector<SE3d>& T_w_c_samples, double t_s, std::uint64_t frame_index,
              cv::Mat* out);

  // Radiance without the photometric chain (0..255 floats), for geometry tests.
  void RenderRadiance(const Scene& scene, const SE3d& T_w_c, cv::Mat* out_f32) const;

  // The exposure gain at time t_s: the slow sinusoid times the auto-exposure steps (deterministic for the seed).
  double ExposureGain(double t_s) const;

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  Renderer() = default;
  void Accumulate(const Scene& scene, const SE3d& T_w_c, float weight, cv::Mat* acc) const;

  int width_ = 0, height_ = 0;
  PhotometricOptions options_;
  std::vector<Eigen::Vector3f> bearings_;  // unit rays in the camera frame, row-major; zero where invalid
  std::vector<float> pixel_angle_;         // angular size of each pixel (radians)
  // Per 16 x 16 tile, the bearings of its corners pushed 2 px outwards (so the straight-sided pyramid through
  // them contains the tile's slightly curved rays), in order TL, TR, BR, BL; `tile_cullable_` is false where a
  // corner has no ray, and the tile then tests every object.
  static constexpr int kTile = 16;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<std::array<Eigen::Vector3f, 4>> tile_corners_;
  std::vector<char> tile_cullable_;
  cv::Mat vignette_;                       // CV_32F gain per pixel
  cv::Mat accumulator_;                    // CV_32F radiance of the current frame, reused across frames
};

}  // namespace attslam::synth
