#include "runtime/geometry/two_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

namespace attslam::geometry {
namespace {

constexpr double kWidth = 752.0, kHeight = 480.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Eigen::Matrix3d TestK() {
  Eigen::Matrix3d K;
  K << 458.0, 0.0, 367.0, 0.0, 457.0, 248.0, 0.0, 0.0, 1.0;
  return K;
}

bool InImage(const Eigen::Vector2d& x, double margin) {
  return x.x() >= margin && x.y() >= margin && x.x() <= kWidth - 1 - margin && x.y() <= kHeight - 1 - margin;
}

// Camera 2 seen from camera 1: centre moved sideways (mostly +x, some y and z) and turned by ~3.7 deg.
SE3d SidewaysMotion(double baseline) {
  const SE3d T_c1_c2(ExpSO3(Eigen::Vector3d(0.02, -0.06, 0.015)),
                     baseline * Eigen::Vector3d(1.0, 0.1, 0.2).normalized());
  return T_c1_c2.inverse();
}

// A synthetic two-view problem with known truth. kp2 is stored in a shuffled order, and both keypoint arrays
// carry unmatched extras, so the matches really index.
struct Scene {
  Eigen::Matrix3d K = TestK();
  SE3d T_c2_c1;
  std::vector<Eigen::Vector2d> kp1, kp2;
  std::vector<TwoViewMatch> matches;
  std::vector<Eigen::Vector3d> truth_c1;  // per match
  std::vector<bool> inlier;               // per match: kp2 is the true projection (plus noise)
};

// sample_point(rng) draws a camera-1 point; it is kept when it projects into both images.
Scene MakeScene(const SE3d& T_c2_c1, int num_points, double noise_px, double outlier_fraction, std::uint64_t seed,
                const std::function<Eigen::Vector3d(std::mt19937_64&)>& sample_point) {
  Scene s;
  s.T_c2_c1 = T_c2_c1;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::uniform_real_distribution<double> u(0.0, kWidth - 1), v(0.0, kHeight - 1), unit(0.0, 1.0);
  std::vector<Eigen::Vector2d> x2_in_order;
  while (static_cast<int>(s.truth_c1.size()) < num_points) {
    const Eigen::Vector3d X1 = sample_point(rng);
    const Eigen::Vector3d X2 = T_c2_c1 * X1;
    if (X1.z() <= 0.1 || X2.z() <= 0.1) continue;
    const Eigen::Vector2d x1 = (s.K * X1).hnormalized(), x2 = (s.K * X2).hnormalized();
    if (!InImage(x1, 5.0) || !InImage(x2, 5.0)) continue;
    Eigen::Vector2d n1(noise(rng), noise(rng)), n2(noise(rng), noise(rng));
    Eigen::Vector2d x2_obs = x2 + n2;
    const bool outlier = unit(rng) < outlier_fraction;
    if (outlier) {
      do {
        x2_obs = Eigen::Vector2d(u(rng), v(rng));
      } while ((x2_obs - x2).norm() < 30.0);
    }
    s.kp1.push_back(x1 + n1);
    x2_in_order.push_back(x2_obs);
    s.truth_c1.push_back(X1);
    s.inlier.push_back(!outlier);
  }
  std::vector<int> perm(x2_in_order.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  s.kp2.resize(x2_in_order.size());
  for (std::size_t i = 0; i < perm.size(); ++i) {
    s.kp2[static_cast<std::size_t>(perm[i])] = x2_in_order[i];
    s.matches.push_back({static_cast<int>(i), perm[i]});
  }
  for (int i = 0; i < 20; ++i) {  // unmatched keypoints
    s.kp1.emplace_back(u(rng), v(rng));
    s.kp2.emplace_back(u(rng), v(rng));
  }
  return s;
}

// Points uniform in the image of camera 1 at depths in [z_min, z_max].
std::function<Eigen::Vector3d(std::mt19937_64&)> Volume(double z_min, double z_max) {
  return [z_min, z_max](std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, kWidth - 1), v(0.0, kHeight - 1), z(z_min, z_max);
    const Eigen::Vector3d ray = TestK().inverse() * Eigen::Vector3d(u(rng), v(rng), 1.0);
    return Eigen::Vector3d(ray * z(rng));
  };
}

// Points uniform in the image of camera 1 on the plane n^T X = d: a wall at ~5 m, tilted.
std::function<Eigen::Vector3d(std::mt19937_64&)> Plane() {
  return [](std::mt19937_64& rng) {
    const Eigen::Vector3d n = Eigen::Vector3d(0.25, -0.15, 1.0).normalized();
    const double d = 5.0;
    std::uniform_real_distribution<double> u(0.0, kWidth - 1), v(0.0, kHeight - 1);
    const Eigen::Vector3d ray = TestK().inverse() * Eigen::Vector3d(u(rng), v(rng), 1.0);
    return Eigen::Vector3d(ray * (d / n.dot(ray)));
  };
}

Result<TwoViewResult> RunInit(const Scene& s, const TwoViewOptions& options = {}) {
  return InitializeTwoView(options, s.K, s.kp1, s.kp2, s.matches);
}

struct Errors {
  double rotation_deg = 0, translation_deg = 0;
  double triangulated_fraction = 0;  // of the true inliers
  int outliers_triangulated = 0;
  double median_point_error = 0, p95_point_error = 0, max_point_error = 0;  // |s X - X_true| / |X_true|
  double scale_error = 0;  // |median(|X_true| / |X|) / |t_true| - 1|: the map's scale agrees with |t| = 1
};

Errors Measure(const Scene& s, const TwoViewResult& r) {
  Errors e;
  const Eigen::Matrix3d dR = r.T_c2_c1.rotation() * s.T_c2_c1.rotation().transpose();
  e.rotation_deg = LogSO3(Eigen::Quaterniond(dR)).norm() * kRadToDeg;
  const Eigen::Vector3d t_true = s.T_c2_c1.translation();
  const double cos_t = r.T_c2_c1.translation().normalized().dot(t_true.normalized());
  e.translation_deg = std::acos(std::clamp(cos_t, -1.0, 1.0)) * kRadToDeg;
  // |t| = 1 in the result, so the true scale of the reconstruction is |t_true|.
  const double scale = t_true.norm();
  std::vector<double> rel, ratio;
  int inliers = 0, inliers_triangulated = 0;
  for (std::size_t i = 0; i < s.matches.size(); ++i) {
    inliers += s.inlier[i];
    if (!r.triangulated[i]) continue;
    if (!s.inlier[i]) {
      ++e.outliers_triangulated;
      continue;
    }
    ++inliers_triangulated;
    rel.push_back((scale * r.points_c1[i] - s.truth_c1[i]).norm() / s.truth_c1[i].norm());
    ratio.push_back(s.truth_c1[i].norm() / r.points_c1[i].norm());
  }
  e.triangulated_fraction = static_cast<double>(inliers_triangulated) / inliers;
  if (!rel.empty()) {
    std::sort(rel.begin(), rel.end());
    e.median_point_error = rel[rel.size() / 2];
    e.p95_point_error = rel[static_cast<std::size_t>(0.95 * static_cast<double>(rel.size() - 1))];
    e.max_point_error = rel.back();
    std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2), ratio.end());
    e.scale_error = std::abs(ratio[ratio.size() / 2] / scale - 1.0);
  }
  return e;
}

void Report(const char* name, const TwoViewResult& r, const Errors& e) {
  std::printf(
      "%s: model %s S_H %.1f S_F %.1f R_H %.3f | rot %.4f deg, t dir %.4f deg, triangulated %d (%.1f%% of "
      "inliers, %d outliers), parallax %.2f deg, point error median %.3f%% p95 %.3f%% max %.3f%%, scale %.3f%%\n",
      name, std::string(TwoViewModelName(r.model)).c_str(), r.score_h, r.score_f, r.score_h / (r.score_h + r.score_f),
      e.rotation_deg, e.translation_deg, r.num_triangulated, 100 * e.triangulated_fraction, e.outliers_triangulated,
      r.parallax_deg, 100 * e.median_point_error, 100 * e.p95_point_error, 100 * e.max_point_error,
      100 * e.scale_error);
}

void ExpectAccurate(const Scene& s, const TwoViewResult& r, const Errors& e) {
  EXPECT_LT(e.rotation_deg, 0.5);
  EXPECT_LT(e.translation_deg, 2.0);
  EXPECT_GE(e.triangulated_fraction, 0.80);
  EXPECT_LE(e.outliers_triangulated, 1);  // a random outlier may fall on its epipolar line by chance
  // Up to the scale |t_true|: each point carries its own triangulation noise, ~1.5% of the depth for 0.5 px at
  // 6 deg of parallax (more for the far ones), so the typical point is held to 2% and the tail to 6%.
  EXPECT_LT(e.median_point_error, 0.02);
  EXPECT_LT(e.p95_point_error, 0.06);
  EXPECT_LT(e.scale_error, 0.02);
  EXPECT_NEAR(r.T_c2_c1.translation().norm(), 1.0, 1e-12);
  EXPECT_EQ(r.num_triangulated, std::count(r.triangulated.begin(), r.triangulated.end(), true));
  EXPECT_GE(r.parallax_deg, 1.0);
  ASSERT_EQ(r.points_c1.size(), s.matches.size());
  for (std::size_t i = 0; i < s.matches.size(); ++i) {
    if (!r.triangulated[i]) {
      EXPECT_EQ(r.points_c1[i], Eigen::Vector3d::Zero()) << "match " << i;
    }
  }
}

TEST(InitializeTwoView, GeneralSceneChoosesFundamental) {
  const Scene s = MakeScene(SidewaysMotion(0.6), 300, 0.5, 0.10, 11, Volume(3.0, 8.0));
  const auto r = RunInit(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->model, TwoViewModel::kFundamental) << r->message;
  EXPECT_LE(r->score_h / (r->score_h + r->score_f), 0.40);
  const Errors e = Measure(s, *r);
  Report("general", *r, e);
  ExpectAccurate(s, *r, e);
}

// A plane fits both models about equally (R_H between 0.40 and 0.50): F is tried first, fails (its points do not
// triangulate), and H makes the map.
TEST(InitializeTwoView, PlanarSceneChoosesHomography) {
  const Scene s = MakeScene(SidewaysMotion(0.6), 300, 0.5, 0.10, 12, Plane());
  const auto r = RunInit(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->model, TwoViewModel::kHomography) << r->message;
  EXPECT_GT(r->score_h / (r->score_h + r->score_f), 0.40);
  EXPECT_EQ(r->failure, TwoViewFailure::kNone);
  const Errors e = Measure(s, *r);
  Report("planar", *r, e);
  ExpectAccurate(s, *r, e);
}

TEST(InitializeTwoView, PureRotationAndTinyBaselineFailOnParallax) {
  const SE3d rotation_only(ExpSO3(Eigen::Vector3d(0.02, -0.06, 0.015)), Eigen::Vector3d::Zero());
  const Scene rot = MakeScene(rotation_only, 300, 0.5, 0.10, 13, Volume(3.0, 8.0));
  const Scene tiny = MakeScene(SidewaysMotion(0.01), 300, 0.5, 0.10, 14, Volume(3.0, 8.0));
  const Scene tiny_plane = MakeScene(SidewaysMotion(0.01), 300, 0.5, 0.10, 15, Plane());
  // Without noise a pure rotation is an exact homography K R K^-1: K^-1 H K has three equal singular values.
  const Scene exact_rot = MakeScene(rotation_only, 300, 0.0, 0.0, 16, Volume(3.0, 8.0));
  const auto exact = RunInit(exact_rot);
  ASSERT_TRUE(exact.ok());
  EXPECT_EQ(exact->model, TwoViewModel::kNone);
  EXPECT_NE(exact->message.find("pure rotation, no parallax"), std::string::npos) << exact->message;
  EXPECT_EQ(exact->failure, TwoViewFailure::kPureRotation);
  EXPECT_EQ(TwoViewFailureName(exact->failure), "pure_rotation");
  for (const Scene* s : {&rot, &tiny, &tiny_plane}) {
    const auto r = RunInit(*s);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    std::printf("no parallax: %s\n", r->message.c_str());
    EXPECT_EQ(r->model, TwoViewModel::kNone);
    EXPECT_NE(r->message.find("parallax"), std::string::npos) << r->message;
    EXPECT_LT(r->parallax_deg, 1.0);
    EXPECT_EQ(r->num_triangulated, 0);
    EXPECT_EQ(std::count(r->triangulated.begin(), r->triangulated.end(), true), 0);
    EXPECT_EQ(r->T_c2_c1.translation(), Eigen::Vector3d::Zero());
  }
}

TEST(InitializeTwoView, TooFewMatchesIsNotAnError) {
  Scene s = MakeScene(SidewaysMotion(0.6), 300, 0.5, 0.0, 16, Volume(3.0, 8.0));
  s.matches.resize(7);
  auto r = RunInit(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->model, TwoViewModel::kNone);
  EXPECT_EQ(r->message, "too few matches: 7, need at least 8");
  EXPECT_EQ(r->triangulated.size(), 7u);
  s.matches.clear();
  r = RunInit(s);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->model, TwoViewModel::kNone);
  // Enough for the 8-point sets but fewer than min_triangulated = 50 good points.
  s = MakeScene(SidewaysMotion(0.6), 40, 0.5, 0.0, 16, Volume(3.0, 8.0));
  r = RunInit(s);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->model, TwoViewModel::kNone);
  EXPECT_NE(r->message.find("too few triangulated"), std::string::npos) << r->message;
  // The same matches initialise when fewer are required.
  TwoViewOptions relaxed;
  relaxed.min_triangulated = 30;
  r = RunInit(s, relaxed);
  ASSERT_TRUE(r.ok());
  EXPECT_NE(r->model, TwoViewModel::kNone) << r->message;
}

TEST(InitializeTwoView, BadInputIsAnError) {
  Scene s = MakeScene(SidewaysMotion(0.6), 100, 0.5, 0.0, 17, Volume(3.0, 8.0));
  const int n2 = static_cast<int>(s.kp2.size());
  s.matches[5].i2 = n2;
  auto r = RunInit(s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().message(), "two-view initialisation: match 5: i2 = " + std::to_string(n2) +
                                      " out of range [0, " + std::to_string(n2) + ")");
  s.matches[5].i2 = 0;
  s.matches[9].i1 = -1;
  r = RunInit(s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("match 9: i1 = -1 out of range"), std::string::npos) << r.status().ToString();
  s.matches[9].i1 = 9;
  s.kp1[s.matches[3].i1].x() = std::numeric_limits<double>::quiet_NaN();
  r = RunInit(s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("match 3: keypoint i1 = 3 is not finite"), std::string::npos)
      << r.status().ToString();
  s.kp1[3].x() = 100.0;
  ASSERT_TRUE(RunInit(s).ok());

  Eigen::Matrix3d K_singular = s.K;
  K_singular.row(2).setZero();
  r = InitializeTwoView({}, K_singular, s.kp1, s.kp2, s.matches);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("K must be a finite invertible"), std::string::npos) << r.status().ToString();

  TwoViewOptions bad;
  bad.sigma = 0.0;
  r = RunInit(s, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "TwoViewOptions.sigma: must be > 0 and finite, got 0");
  bad = {};
  bad.ransac_iterations = 0;
  EXPECT_EQ(bad.Validate().message(), "TwoViewOptions.ransac_iterations: must be > 0, got 0");
  bad = {};
  bad.h_score_ratio = 1.5;
  EXPECT_EQ(bad.Validate().message(), "TwoViewOptions.h_score_ratio: must be in [0, 1], got 1.5");
  bad = {};
  bad.f_first_ratio = 0.6;
  EXPECT_EQ(bad.Validate().message(), "TwoViewOptions.f_first_ratio: must be in [0, h_score_ratio], got 0.6");
  bad = {};
  bad.min_parallax_deg = -1.0;
  EXPECT_EQ(bad.Validate().message(), "TwoViewOptions.min_parallax_deg: must be in [0, 90), got -1");
  bad = {};
  bad.min_triangulated = -3;
  EXPECT_EQ(bad.Validate().message(), "TwoViewOptions.min_triangulated: must be >= 0, got -3");
  EXPECT_TRUE(TwoViewOptions{}.Validate().ok());
}

void ExpectIdentical(const TwoViewResult& a, const TwoViewResult& b) {
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.score_h, b.score_h);
  EXPECT_EQ(a.score_f, b.score_f);
  EXPECT_EQ(a.T_c2_c1.matrix(), b.T_c2_c1.matrix());
  EXPECT_EQ(a.points_c1, b.points_c1);
  EXPECT_EQ(a.triangulated, b.triangulated);
  EXPECT_EQ(a.num_triangulated, b.num_triangulated);
  EXPECT_EQ(a.parallax_deg, b.parallax_deg);
  EXPECT_EQ(a.message, b.message);
}

TEST(InitializeTwoView, SameSeedSameResult) {
  const Scene s = MakeScene(SidewaysMotion(0.6), 300, 0.5, 0.10, 18, Volume(3.0, 8.0));
  for (const bool refit : {true, false}) {
    TwoViewOptions options;
    options.seed = 42;
    options.refit_inliers = refit;
    const auto a = RunInit(s, options);
    const auto b = RunInit(s, options);
    options.parallel = false;
    const auto serial = RunInit(s, options);
    ASSERT_TRUE(a.ok() && b.ok() && serial.ok());
    ASSERT_EQ(a->model, TwoViewModel::kFundamental) << a->message;
    ExpectIdentical(*a, *b);
    ExpectIdentical(*a, *serial);
    // Another seed draws other 8-point sets: the same motion, from other RANSAC winners (whose re-fits on all
    // inliers may converge to the same model).
    options.seed = 43;
    const auto c = RunInit(s, options);
    ASSERT_TRUE(c.ok());
    ASSERT_EQ(c->model, TwoViewModel::kFundamental) << c->message;
    if (!refit) {
      EXPECT_NE(a->score_f, c->score_f);
    }
    const Errors e = Measure(s, *c);
    EXPECT_LT(e.rotation_deg, refit ? 0.5 : 1.0);
    EXPECT_LT(e.translation_deg, refit ? 2.0 : 5.0);
  }
}

}  // namespace
}  // namespace attslam::geometry
