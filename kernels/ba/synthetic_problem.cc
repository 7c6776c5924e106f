#include "kernels/ba/synthetic_problem.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/rotation.h"

namespace attslam::kernels::ba {
namespace {

// Distributions written out so that a seed gives the same problem with every standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double Uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Int(int lo, int hi) { return lo + static_cast<int>(Uniform() * (hi - lo + 1)); }  // [lo, hi]
  double Normal() {                                                                     // Box-Muller
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  Eigen::Vector3d Normal3() { return {Normal(), Normal(), Normal()}; }

 private:
  std::mt19937_64 gen_;
};

constexpr double kFx = 458.654, kFy = 457.296, kCx = 367.215, kCy = 248.375;  // EuRoC cam0
constexpr double kWidth = 752.0, kHeight = 480.0, kMargin = 10.0;
constexpr double kK1 = -0.02, kK2 = 0.002;  // BAL radial distortion of the synthetic cameras

}  // namespace

SyntheticProblem MakeSyntheticProblem(const SyntheticOptions& o) {
  Rng rng(o.seed);
  const int nc = o.num_fixed_cameras + o.num_free_cameras;
  // Pinhole poses (camera looks down +z): a sideways trajectory with a slow yaw and a little bob.
  std::vector<Eigen::Matrix3d> R_c_w(nc);
  std::vector<Eigen::Vector3d> t_c_w(nc), centre(nc);
  for (int k = 0; k < nc; ++k) {
    const Eigen::Matrix3d R_w_c = ExpSO3(Eigen::Vector3d(0.01 * std::sin(0.7 * k), 0.02 * k, 0.0)).toRotationMatrix();
    centre[k] = Eigen::Vector3d(o.baseline * k, 0.05 * std::sin(0.9 * k), 0.02 * std::cos(0.5 * k));
    R_c_w[k] = R_w_c.transpose();
    t_c_w[k] = -R_c_w[k] * centre[k];
  }
  auto project = [&](int k, const Eigen::Vector3d& X, Eigen::Vector2d* uv) {
    const Eigen::Vector3d p = R_c_w[k] * X + t_c_w[k];
    *uv = Eigen::Vector2d(kFx * p.x() / p.z() + kCx, kFy * p.y() / p.z() + kCy);
    return p.z() > 0.1 && uv->x() >= kMargin && uv->x() < kWidth - kMargin && uv->y() >= kMargin &&
           uv->y() < kHeight - kMargin;
  };

  SyntheticProblem out;
  Problem& truth = out.truth;
  truth.model = o.model;
  truth.cameras.resize(nc);
  const Eigen::Matrix3d F = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // pinhole camera -> BAL camera frame
  for (int k = 0; k < nc; ++k) {
    Camera& c = truth.cameras[k];
    c.fixed = k < o.num_fixed_cameras;
    if (o.model == CameraModel::kPinhole) {
      c.q_c_w = Eigen::Quaterniond(R_c_w[k]);
      c.t_c_w = t_c_w[k];
      c.intrinsics = {kFx, kFy, kCx, kCy};
    } else {
      c.q_c_w = Eigen::Quaterniond(Eigen::Matrix3d(F * R_c_w[k]));
      c.t_c_w = F * t_c_w[k];
      c.intrinsics = {kFx, kK1, kK2, 0.0};
    }
  }
  std::vector<double> octave_cdf(o.num_octaves);
  double total = 0.0;
  for (int l = 0; l < o.num_octaves; ++l) octave_cdf[l] = (total += std::pow(1.0 / 1.2, l));

  const Eigen::Matrix3d K_inv = Eigen::Vector3d(1.0 / kFx, 1.0 / kFy, 1.0).asDiagonal();
  for (int j = 0; j < o.num_points; ++j) {
    Eigen::Vector3d X;
    std::vector<int> views;
    std::vector<Eigen::Vector2d> uvs;
    for (int attempt = 0; attempt < 100 && static_cast<int>(views.size()) < 2; ++attempt) {
      const int len = std::min(nc, rng.Int(o.min_views, o.max_views));
      const int start = rng.Int(0, nc - len);
      const int mid = start + len / 2;
      const Eigen::Vector3d ray(rng.Uniform(kMargin, kWidth - kMargin) - kCx,
                                rng.Uniform(kMargin, kHeight - kMargin) - kCy, 1.0);
      X = centre[mid] + R_c_w[mid].transpose() * (rng.Uniform(o.min_depth, o.max_depth) * (K_inv * ray));
      views.clear();
      uvs.clear();
      for (int k = start; k < start + len; ++k) {
        Eigen::Vector2d uv;
        if (!project(k, X, &uv)) continue;
        views.push_back(k);
        uvs.push_back(uv);
      }
    }
    truth.points.push_back(Point{X, false});
    for (std::size_t v = 0; v < views.size(); ++v) {
      const double pick = rng.Uniform() * total;
      const int octave =
          static_cast<int>(std::lower_bound(octave_cdf.begin(), octave_cdf.end(), pick) - octave_cdf.begin());
      const double sigma = std::pow(1.2, std::min(octave, o.num_octaves - 1));
      Observation ob;
      ob.camera = views[v];
      ob.point = j;
      if (o.model == CameraModel::kPinhole) {
        ob.uv = uvs[v];
      } else {
        Eigen::Vector2d r;
        BalModel::Residual(CameraState::From(truth.cameras[views[v]]), X, Eigen::Vector2d::Zero(), &r);
        ob.uv = r;  // the prediction itself
      }
      ob.uv += o.pixel_noise * sigma * Eigen::Vector2d(rng.Normal(), rng.Normal());
      ob.information = 1.0 / (sigma * sigma);
      ob.weight = o.min_weight >= 1.0 ? 1.0 : rng.Uniform(o.min_weight, 1.0);
      const bool corrupt = rng.Uniform() < o.corrupted_fraction;
      if (corrupt) {
        const double angle = rng.Uniform(0.0, 2.0 * M_PI);
        ob.uv += o.corrupted_pixels * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      }
      truth.observations.push_back(ob);
      out.corrupted.push_back(corrupt ? 1 : 0);
    }
  }

  out.initial = truth;
  for (Camera& c : out.initial.cameras) {
    if (c.fixed) continue;
    c.q_c_w = (ExpSO3(o.rotation_noise * rng.Normal3()) * c.q_c_w).normalized();
    c.t_c_w += o.translation_noise * rng.Normal3();
  }
  for (Point& p : out.initial.points) p.p_w += o.point_noise * rng.Normal3();
  return out;
}

}  // namespace attslam::kernels::ba
