#include "runtime/synth/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace attslam::synth {
namespace {

// splitmix64: a counter-based generator, so the noise of pixel i in frame k does not depend on thread order.
inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A standard normal deviate per key: the sum of four uniforms from one 64-bit hash (16 bits each), centred and
// scaled to unit variance (Irwin-Hall, n = 4: variance 1/3). Close enough to Gaussian for sensor noise, and
// without the log and cos of Box-Muller on every pixel.
inline float Gaussian(std::uint64_t key) {
  const std::uint64_t r = SplitMix64(key);
  const float sum = static_cast<float>((r & 0xffff) + ((r >> 16) & 0xffff) + ((r >> 32) & 0xffff) + (r >> 48));
  constexpr float kScale = 1.7320508f / 65536.0f;  // sqrt(3) / 2^16
  return (sum - 2.0f * 65535.0f) * kScale;
}

// log2 for the level of detail: the float's exponent plus a quadratic in its mantissa y in [1, 2), within 0.005
// of std::log2 — far below what a mip blend can show. x must be a positive normal float.
inline float FastLog2(float x) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  const int exponent = static_cast<int>((bits >> 23) & 0xff) - 127;
  bits = (bits & 0x007fffffu) | 0x3f800000u;
  float y = 0;
  std::memcpy(&y, &bits, sizeof y);
  return static_cast<float>(exponent) + (-0.34484843f * y + 2.02466578f) * y - 1.67487759f;
}

// Sample half a level sharper than the footprint: the isotropic filter already over-blurs along the short axis
// of the footprint, and a real lens keeps that detail.
constexpr float kLodBias = -0.5f;

}  // namespace

Status PhotometricOptions::Validate() const {
  if (!(noise_sigma >= 0 && noise_sigma < 64)) return Status::InvalidArgument("noise: must be in [0, 64) grey levels");
  if (!(vignetting >= 0 && vignetting < 1)) return Status::InvalidArgument("vignetting: must be in [0, 1)");
  if (!(brightness_amplitude >= 0 && brightness_amplitude < 1)) {
    return Status::InvalidArgument("brightness_amplitude: must be in [0, 1)");
  }
  if (!(brightness_period_s > 0)) return Status::InvalidArgument("brightness_period_s: must be > 0");
  if (!(exposure_step_amplitude >= 0 && exposure_step_amplitude < 1)) {
    return Status::InvalidArgument("exposure_step_amplitude: must be in [0, 1)");
  }
  if (!(exposure_step_s > 0.5)) return Status::InvalidArgument("exposure_step_s: must be > 0.5 s");
  return Status::Ok();
}

Result<Renderer> Renderer::Create(const Camera& camera, const PhotometricOptions& options) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  Renderer r;
  r.width_ = camera.width();
  r.height_ = camera.height();
  r.options_ = options;
  const std::size_t n = static_cast<std::size_t>(r.width_) * static_cast<std::size_t>(r.height_);
  r.bearings_.assign(n, Eigen::Vector3f::Zero());
  r.pixel_angle_.assign(n, 0.0f);
  r.vignette_.create(r.height_, r.width_, CV_32F);
  const double cx = camera.cx(), cy = camera.cy();
  const double r_max2 = std::max({cx * cx + cy * cy, (r.width_ - cx) * (r.width_ - cx) + cy * cy,
                                  cx * cx + (r.height_ - cy) * (r.height_ - cy),
                                  (r.width_ - cx) * (r.width_ - cx) + (r.height_ - cy) * (r.height_ - cy)});
  for (int y = 0; y < r.height_; ++y) {
    for (int x = 0; x < r.width_; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * r.width_ + x;
      Eigen::Vector3d b, bx;
      if (camera.Unproject(Eigen::Vector2d(x, y), &b) != UnprojectStatus::kOk) continue;
      r.bearings_[i] = b.cast<float>();
      // Angle to the bearing of the neighbouring pixel: the pixel's angular size where the lens compresses it.
      const double step = x + 1 < r.width_ ? 1.0 : -1.0;
      if (camera.Unproject(Eigen::Vector2d(x + step, y), &bx) == UnprojectStatus::kOk) {
        r.pixel_angle_[i] = static_cast<float>(std::acos(std::clamp(b.dot(bx), -1.0, 1.0)));
      } else {
        r.pixel_angle_[i] = static_cast<float>(1.0 / camera.fx());
      }
      const double rr = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / r_max2;
      r.vignette_.at<float>(y, x) = static_cast<float>(1.0 - options.vignetting * rr);
    }
  }
  r.tiles_x_ = (r.width_ + kTile - 1) / kTile;
  r.tiles_y_ = (r.height_ + kTile - 1) / kTile;
  r.tile_corners_.resize(static_cast<std::size_t>(r.tiles_x_ * r.tiles_y_));
  r.tile_cullable_.assign(r.tile_corners_.size(), 1);
  for (int ty = 0; ty < r.tiles_y_; ++ty) {
    for (int tx = 0; tx < r.tiles_x_; ++tx) {
      const double x0 = tx * kTile - 2.0, y0 = ty * kTile - 2.0;
      const double x1 = std::min(tx * kTile + kTile - 1, r.width_ - 1) + 2.0;
      const double y1 = std::min(ty * kTile + kTile - 1, r.height_ - 1) + 2.0;
      const Eigen::Vector2d corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
      const std::size_t t = static_cast<std::size_t>(ty * r.tiles_x_ + tx);
      for (int c = 0; c < 4; ++c) {
        Eigen::Vector3d b;
        if (camera.Unproject(corners[c], &b) != UnprojectStatus::kOk || b.z() <= 0.05) {
          r.tile_cullable_[t] = 0;
          break;
        }
        r.tile_corners_[t][static_cast<std::size_t>(c)] = b.cast<float>();
      }
    }
  }
  return r;
}

void Renderer::Accumulate(const Scene& scene, const SE3d& T_w_c, float weight, cv::Mat* acc) const {
  const Eigen::Matrix3f R_w_c = T_w_c.rotation().cast<float>();
  const Eigen::Vector3f o = scene.ToLocal(T_w_c.translation());
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_y_), [&](const tbb::blocked_range<int>& tile_rows) {
    Hit hit;
    Scene::Candidates candidates;
    for (int ty = tile_rows.begin(); ty < tile_rows.end(); ++ty) {
      for (int tx = 0; tx < tiles_x_; ++tx) {
        const std::size_t t = static_cast<std::size_t>(ty * tiles_x_ + tx);
        if (tile_cullable_[t]) {
          Eigen::Vector3f corners[4];
          for (int c = 0; c < 4; ++c) corners[c] = R_w_c * tile_corners_[t][static_cast<std::size_t>(c)];
          scene.Cull(o, corners, &candidates);
        } else {
          scene.AllCandidates(&candidates);
        }
        const int y_end = std::min((ty + 1) * kTile, height_), x_end = std::min((tx + 1) * kTile, width_);
        for (int y = ty * kTile; y < y_end; ++y) {
          float* out = acc->ptr<float>(y);
          for (int x = tx * kTile; x < x_end; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
            const Eigen::Vector3f& b = bearings_[i];
            if (b.squaredNorm() == 0.0f || !scene.Intersect(o, R_w_c * b, candidates, &hit)) continue;
            // Isotropic filtering of an anisotropic footprint: the pixel covers t a along one surface axis and
            // t a / cos along the other; their geometric mean neither aliases much nor blurs grazing floors away.
            const float footprint_texels =
                hit.t * pixel_angle_[i] / std::sqrt(std::max(hit.cos_incidence, 0.05f)) * hit.texels_per_m;
            const float lod = FastLog2(std::max(footprint_texels, 1e-6f)) + kLodBias;
            out[x] += weight * hit.gain * scene.texture(hit.texture).Sample(hit.u, hit.v, lod);
          }
        }
      }
    }
  });
}

void Renderer::RenderRadiance(const Scene& scene, const SE3d& T_w_c, cv::Mat* out_f32) const {
  out_f32->create(height_, width_, CV_32F);
  out_f32->setTo(0);
  Accumulate(scene, T_w_c, 1.0f, out_f32);
}

double Renderer::ExposureGain(double t_s) const {
  double gain = 1.0 + options_.brightness_amplitude * std::sin(6.283185307179586 * t_s / options_.brightness_period_s);
  if (options_.exposure_step_amplitude <= 0 || t_s <= 0) return gain;
  // Segment k covers [k T, (k + 1) T); its step happens at a seeded moment inside it and multiplies the level by a
  // seeded factor. The level at t is the product of the factors of the steps before it, the last one eased in.
  const double T = options_.exposure_step_s;
  const double a = options_.exposure_step_amplitude;
  auto uniform = [this](std::uint64_t k, std::uint64_t salt) {
    return static_cast<double>(SplitMix64(options_.seed * 0x100000001B3ull + k * 2 + salt) >> 11) * 0x1.0p-53;
  };
  double level = 1.0;
  const auto segments = static_cast<std::uint64_t>(t_s / T);
  for (std::uint64_t k = 0; k <= segments; ++k) {
    const double at = (static_cast<double>(k) + 0.2 + 0.6 * uniform(k, 0)) * T;
    if (at >= t_s) break;
    const double u = uniform(k, 1);
    // Darker and brighter equally likely, symmetric in log: 1 / (1 + x) or 1 + x with x uniform in [0, a].
    const double factor = u < 0.5 ? 1.0 / (1.0 + a * (1.0 - 2.0 * u)) : 1.0 + a * (2.0 * u - 1.0);
    constexpr double kEase = 0.3;  // s
    const double w = std::min(1.0, (t_s - at) / kEase);
    level *= 1.0 + (factor - 1.0) * (w * w * (3.0 - 2.0 * w));  // smoothstep
  }
  return gain * level;
}

void Renderer::Render(const Scene& scene, const std::vector<SE3d>& T_w_c_samples, double t_s,
                      std::uint64_t frame_index, cv::Mat* out) {
  ATTSLAM_CHECK(!T_w_c_samples.empty());
  cv::Mat& acc = accumulator_;
  acc.create(height_, width_, CV_32F);
  acc.setTo(0);
  const float w = 1.0f / static_cast<float>(T_w_c_samples.size());
  for (const SE3d& T : T_w_c_samples) Accumulate(scene, T, w, &acc);

  const float gain = static_cast<float>(ExposureGain(t_s));
  const float sigma = static_cast<float>(options_.noise_sigma);
  const std::uint64_t frame_key = SplitMix64(options_.seed ^ SplitMix64(frame_index + 1));
  out->create(height_, width_, CV_8UC1);
  tbb::parallel_for(tbb::blocked_range<int>(0, height_, 16), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const float* a = acc.ptr<float>(y);
      const float* v = vignette_.ptr<float>(y);
      std::uint8_t* o = out->ptr<std::uint8_t>(y);
      for (int x = 0; x < width_; ++x) {
        float value = a[x] * gain * v[x];
        if (sigma > 0) value += sigma * Gaussian(frame_key + static_cast<std::uint64_t>(y) * width_ + x);
        o[x] = static_cast<std::uint8_t>(std::clamp(value + 0.5f, 0.0f, 255.0f));  // round half up
      }
    }
  });
}

}  // namespace attslam::synth
