#include "runtime/core/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

namespace attslam {
namespace {

constexpr double kPi = 3.14159265358979323846;

// TUM-VI-like cam0, 512x512 equidistant; its corners lie beyond 90 degrees from the axis.
CameraCalibration TumViCam0() {
  CameraCalibration c;
  c.model = CameraModelType::kEquidistant;
  c.width = 512;
  c.height = 512;
  c.fx = 190.978;
  c.fy = 190.978;
  c.cx = 254.932;
  c.cy = 256.897;
  c.distortion = {0.0034823894, 0.00071503, -0.0020532361, 0.00020293673};
  c.rate_hz = 20;
  return c;
}

Camera Make(const CameraCalibration& c) {
  Result<Camera> cam = Camera::Create(c);
  EXPECT_TRUE(cam.ok()) << cam.status().ToString();
  return std::move(cam).value();
}

// Every 4th pixel of the image and its last row and column, at a fractional offset too.
std::vector<Eigen::Vector2d> DenseGrid(const Camera& cam) {
  std::vector<Eigen::Vector2d> px;
  const double w = cam.width() - 1, h = cam.height() - 1;
  for (double off : {0.0, 0.37}) {
    for (double v = 0; v <= h; v += 4) {
      for (double u = 0; u <= w; u += 4) px.emplace_back(std::min(u + off, w), std::min(v + off, h));
      px.emplace_back(w, std::min(v + off, h));
    }
    for (double u = 0; u <= w; u += 4) px.emplace_back(std::min(u + off, w), h);
  }
  return px;
}

// 3D points that project into the image (through the exact unprojection of random pixels at random depths),
// plus, for the fisheye, points near and on the axis and behind the image plane.
std::vector<Eigen::Vector3d> TestPoints(const Camera& cam) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0, cam.width() - 1), v(0, cam.height() - 1), depth(0.3, 8.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d f;
    if (cam.Unproject(Eigen::Vector2d(u(rng), v(rng)), &f) == UnprojectStatus::kOk) pts.push_back(depth(rng) * f);
  }
  pts.emplace_back(0.0, 0.0, 2.0);
  pts.emplace_back(1e-9, -2e-9, 1.5);
  pts.emplace_back(1e-5, 3e-6, 1.0);
  if (cam.model() == CameraModelType::kEquidistant) {
    pts.emplace_back(1.0, 0.5, -0.2);    // ~100 degrees
    pts.emplace_back(-0.3, 0.1, -2.0);   // ~170 degrees
    pts.emplace_back(0.7, -0.7, 1e-12);  // on the image plane
  }
  return pts;
}

double MaxAbs(const Eigen::MatrixXd& m) {
  return m.cwiseAbs().maxCoeff();
}

class CameraModels : public ::testing::TestWithParam<CameraModelType> {
 protected:
  CameraCalibration Calib() const {
    return GetParam() == CameraModelType::kPinholeRadtan ? EurocCam0Calibration() : TumViCam0();
  }
};

TEST_P(CameraModels, UnprojectProjectRoundTripOverWholeImage) {
  const Camera cam = Make(Calib());
  double worst = 0;
  int failures = 0;
  for (const Eigen::Vector2d& px : DenseGrid(cam)) {
    Eigen::Vector3d f;
    const UnprojectStatus st = cam.Unproject(px, &f);
    if (st != UnprojectStatus::kOk) {
      ++failures;
      ADD_FAILURE() << "pixel " << px.transpose() << ": " << UnprojectStatusName(st);
      continue;
    }
    EXPECT_NEAR(f.norm(), 1.0, 1e-14);
    Eigen::Vector2d back;
    ASSERT_TRUE(cam.Project(f, &back)) << px.transpose();
    ASSERT_TRUE(cam.Project(3.7 * f, &back)) << px.transpose();
    worst = std::max(worst, (back - px).norm());
  }
  EXPECT_EQ(failures, 0);
  EXPECT_LT(worst, 1e-9);
}

TEST_P(CameraModels, ProjectUnprojectRoundTrip) {
  const Camera cam = Make(Calib());
  for (const Eigen::Vector3d& p : TestPoints(cam)) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.Project(p, &px)) << p.transpose();
    Eigen::Vector3d f;
    ASSERT_EQ(cam.Unproject(px, &f), UnprojectStatus::kOk) << p.transpose();
    EXPECT_LT((f - p.normalized()).norm(), 1e-11) << p.transpose();
  }
}

TEST_P(CameraModels, ProjectJacobianMatchesNumeric) {
  const Camera cam = Make(Calib());
  for (const Eigen::Vector3d& p : TestPoints(cam)) {
    Eigen::Vector2d px;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(cam.Project(p, &px, &J)) << p.transpose();
    Eigen::Vector2d px_no_jacobian;
    ASSERT_TRUE(cam.Project(p, &px_no_jacobian));
    EXPECT_EQ(px, px_no_jacobian);
    const double h = 1e-6 * std::max(1.0, p.norm());
    Eigen::Matrix<double, 2, 3> J_num;
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector2d a, b;
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(i);
      ASSERT_TRUE(cam.Project(p + e, &a) && cam.Project(p - e, &b)) << p.transpose();
      J_num.col(i) = (a - b) / (2 * h);
    }
    EXPECT_LT(MaxAbs(J - J_num), 1e-6 * std::max(1.0, MaxAbs(J))) << p.transpose() << "\n" << J << "\n" << J_num;
  }
}

TEST_P(CameraModels, DistortJacobiansMatchNumeric) {
  const CameraCalibration calib = Calib();
  const Camera cam = Make(calib);
  const double h = 1e-7;
  for (const Eigen::Vector3d& p : TestPoints(cam)) {
    if (!(p.z() > 0.05 * p.norm())) continue;  // normalised coordinates: front hemisphere
    const Eigen::Vector2d m = p.head<2>() / p.z();
    Eigen::Vector2d md;
    Eigen::Matrix2d J;
    ASSERT_TRUE(cam.Distort(m, &md, &J));
    Eigen::Matrix2d J_num;
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector2d a, b;
      ASSERT_TRUE(cam.Distort(m + h * Eigen::Vector2d::Unit(i), &a) &&
                  cam.Distort(m - h * Eigen::Vector2d::Unit(i), &b));
      J_num.col(i) = (a - b) / (2 * h);
    }
    EXPECT_LT(MaxAbs(J - J_num), 1e-6 * std::max(1.0, MaxAbs(J))) << m.transpose();

    Eigen::Matrix<double, 2, 4> J_d, J_d_num;
    ASSERT_TRUE(cam.DistortJacobianParams(m, &J_d));
    for (int i = 0; i < 4; ++i) {
      CameraCalibration plus = calib, minus = calib;
      plus.distortion[i] += h;
      minus.distortion[i] -= h;
      Eigen::Vector2d a, b;
      ASSERT_TRUE(Make(plus).Distort(m, &a) && Make(minus).Distort(m, &b));
      J_d_num.col(i) = (a - b) / (2 * h);
    }
    EXPECT_LT(MaxAbs(J_d - J_d_num), 1e-6 * std::max(1.0, MaxAbs(J_d))) << m.transpose();
  }
}

TEST_P(CameraModels, IntrinsicsJacobianMatchesNumeric) {
  const CameraCalibration calib = Calib();
  const Camera cam = Make(calib);
  for (const Eigen::Vector3d& p : TestPoints(cam)) {
    Eigen::Matrix<double, 2, 8> J, J_num;
    ASSERT_TRUE(cam.ProjectJacobianIntrinsics(p, &J)) << p.transpose();
    for (int i = 0; i < 8; ++i) {
      CameraCalibration plus = calib, minus = calib;
      double* fields_plus[4] = {&plus.fx, &plus.fy, &plus.cx, &plus.cy};
      double* fields_minus[4] = {&minus.fx, &minus.fy, &minus.cx, &minus.cy};
      const double h = i < 4 ? 1e-4 : 1e-7;
      if (i < 4) {
        *fields_plus[i] += h;
        *fields_minus[i] -= h;
      } else {
        plus.distortion[i - 4] += h;
        minus.distortion[i - 4] -= h;
      }
      Eigen::Vector2d a, b;
      ASSERT_TRUE(Make(plus).Project(p, &a) && Make(minus).Project(p, &b));
      J_num.col(i) = (a - b) / (2 * h);
    }
    EXPECT_LT(MaxAbs(J - J_num), 1e-6 * std::max(1.0, MaxAbs(J))) << p.transpose() << "\n" << J << "\n" << J_num;
  }
}

TEST_P(CameraModels, BatchUndistortMatchesSingle) {
  const Camera cam = Make(Calib());
  const std::vector<Eigen::Vector2d> px = DenseGrid(cam);
  std::vector<Eigen::Vector2d> out(px.size());
  std::vector<UnprojectStatus> status(px.size());
  const int failed = cam.UndistortPoints(px, out, status);
  std::vector<cv::Point2f> px_f, out_f(px.size());
  for (const Eigen::Vector2d& p : px) px_f.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  EXPECT_EQ(cam.UndistortPoints(px_f, out_f), failed);
  int expected_failed = 0;
  for (std::size_t i = 0; i < px.size(); ++i) {
    Eigen::Vector2d single;
    const UnprojectStatus st = cam.UndistortPoint(px[i], &single);
    EXPECT_EQ(st, status[i]);
    EXPECT_EQ(single, out[i]);
    if (st != UnprojectStatus::kOk) {
      ++expected_failed;
      EXPECT_EQ(out[i], px[i]);  // failures pass the input through
    }
    Eigen::Vector2d single_f;
    const UnprojectStatus st_f = cam.UndistortPoint(Eigen::Vector2d(px_f[i].x, px_f[i].y), &single_f);
    EXPECT_EQ(st_f, st);
    // float output: exact up to float rounding (large near 90 degrees on the fisheye)
    EXPECT_NEAR(out_f[i].x, single_f.x(), 1e-6 * std::max(1000.0, std::abs(single_f.x())));
    EXPECT_NEAR(out_f[i].y, single_f.y(), 1e-6 * std::max(1000.0, std::abs(single_f.y())));
  }
  EXPECT_EQ(failed, expected_failed);
  if (GetParam() == CameraModelType::kPinholeRadtan) {
    EXPECT_EQ(failed, 0);
  } else {
    EXPECT_GT(failed, 0);  // the fisheye corners are beyond 90 degrees: no undistorted pinhole pixel
  }
}

INSTANTIATE_TEST_SUITE_P(Models, CameraModels,
                         ::testing::Values(CameraModelType::kPinholeRadtan, CameraModelType::kEquidistant),
                         [](const ::testing::TestParamInfo<CameraModelType>& param_info) {
                           return param_info.param == CameraModelType::kPinholeRadtan ? "Radtan" : "Equidistant";
                         });

// ------------------------------------------------------------------------------------------ against OpenCV

cv::Mat CvK(const CameraCalibration& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}
cv::Mat CvD(const CameraCalibration& c) {
  return (cv::Mat_<double>(1, 4) << c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3]);
}

TEST(CameraOpenCv, RadtanProjectMatchesProjectPoints) {
  const CameraCalibration calib = EurocCam0Calibration();
  const Camera cam = Make(calib);
  std::vector<cv::Point3d> obj;
  for (const Eigen::Vector3d& p : TestPoints(cam)) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> img;
  cv::Mat jac;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CvK(calib), CvD(calib), img, jac);
  for (std::size_t i = 0; i < obj.size(); ++i) {
    const Eigen::Vector3d p(obj[i].x, obj[i].y, obj[i].z);
    Eigen::Vector2d px;
    Eigen::Matrix<double, 2, 3> J;
    Eigen::Matrix<double, 2, 8> J_k;
    ASSERT_TRUE(cam.Project(p, &px, &J) && cam.ProjectJacobianIntrinsics(p, &J_k));
    EXPECT_NEAR(px.x(), img[i].x, 1e-6);
    EXPECT_NEAR(px.y(), img[i].y, 1e-6);
    // OpenCV's Jacobian columns: rvec (3), tvec (3), fx fy, cx cy, k1 k2 p1 p2; with zero pose, d/dtvec = d/dp.
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(J(r, c), jac.at<double>(2 * i + r, 3 + c), 1e-6 * std::abs(J(r, c)) + 1e-9);
      for (int c = 0; c < 8; ++c) {
        EXPECT_NEAR(J_k(r, c), jac.at<double>(2 * i + r, 6 + c), 1e-6 * std::abs(J_k(r, c)) + 1e-9);
      }
    }
  }
}

TEST(CameraOpenCv, EquidistantProjectMatchesFisheyeProjectPoints) {
  const CameraCalibration calib = TumViCam0();
  const Camera cam = Make(calib);
  std::vector<cv::Point3d> obj;
  for (const Eigen::Vector3d& p : TestPoints(cam)) {
    if (p.z() > 0.05 * p.norm()) obj.emplace_back(p.x(), p.y(), p.z());  // cv::fisheye models z > 0 only
  }
  ASSERT_GT(obj.size(), 100u);
  std::vector<cv::Point2d> img;
  cv::fisheye::projectPoints(obj, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CvK(calib), CvD(calib));
  for (std::size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.Project(Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z), &px));
    EXPECT_NEAR(px.x(), img[i].x, 1e-6);
    EXPECT_NEAR(px.y(), img[i].y, 1e-6);
  }
}

TEST(CameraOpenCv, RadtanUndistortMatchesUndistortPoints) {
  const CameraCalibration calib = EurocCam0Calibration();
  const Camera cam = Make(calib);
  const std::vector<Eigen::Vector2d> px = DenseGrid(cam);
  std::vector<cv::Point2d> src, dst;
  for (const Eigen::Vector2d& p : px) src.emplace_back(p.x(), p.y());
  // The default overload stops after 5 fixed-point iterations; ask OpenCV to converge.
  cv::undistortPoints(src, dst, CvK(calib), CvD(calib), cv::noArray(), CvK(calib),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-12));
  std::vector<Eigen::Vector2d> out(px.size());
  ASSERT_EQ(cam.UndistortPoints(px, out), 0);
  double worst = 0;
  for (std::size_t i = 0; i < px.size(); ++i)
    worst = std::max(worst, (out[i] - Eigen::Vector2d(dst[i].x, dst[i].y)).norm());
  EXPECT_LT(worst, 1e-6);

  // ORB-SLAM's undistorted image bounds from the same corners.
  const Result<ImageBounds> bounds = cam.UndistortedImageBounds();
  ASSERT_TRUE(bounds.ok()) << bounds.status().ToString();
  std::vector<cv::Point2d> corners = {{0, 0}, {752, 0}, {0, 480}, {752, 480}}, uc;
  cv::undistortPoints(corners, uc, CvK(calib), CvD(calib), cv::noArray(), CvK(calib),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-12));
  EXPECT_NEAR(bounds->min_x, std::min(uc[0].x, uc[2].x), 1e-6);
  EXPECT_NEAR(bounds->max_x, std::max(uc[1].x, uc[3].x), 1e-6);
  EXPECT_NEAR(bounds->min_y, std::min(uc[0].y, uc[1].y), 1e-6);
  EXPECT_NEAR(bounds->max_y, std::max(uc[2].y, uc[3].y), 1e-6);
}

TEST(CameraOpenCv, EquidistantUndistortMatchesFisheyeUndistortPoints) {
  const CameraCalibration calib = TumViCam0();
  const Camera cam = Make(calib);
  std::vector<Eigen::Vector2d> px;
  std::vector<cv::Point2d> src;
  for (const Eigen::Vector2d& p : DenseGrid(cam)) {
    const double theta_d = Eigen::Vector2d((p.x() - calib.cx) / calib.fx, (p.y() - calib.cy) / calib.fy).norm();
    if (theta_d > 1.3) continue;  // keep to ~75 degrees, where the pinhole pixel is well conditioned
    px.push_back(p);
    src.emplace_back(p.x(), p.y());
  }
  std::vector<cv::Point2d> dst;
  cv::fisheye::undistortPoints(src, dst, CvK(calib), CvD(calib), cv::noArray(), CvK(calib),
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  std::vector<Eigen::Vector2d> out(px.size());
  ASSERT_EQ(cam.UndistortPoints(px, out), 0);
  double worst = 0;
  for (std::size_t i = 0; i < px.size(); ++i)
    worst = std::max(worst, (out[i] - Eigen::Vector2d(dst[i].x, dst[i].y)).norm());
  EXPECT_LT(worst, 1e-6);
}

// ------------------------------------------------------------------------------------- domain and failures

TEST(Camera, CreateRejectsInvalidCalibration) {
  CameraCalibration c = EurocCam0Calibration();
  c.fx = -1;
  const Result<Camera> cam = Camera::Create(c);
  ASSERT_FALSE(cam.ok());
  EXPECT_EQ(cam.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(cam.status().message(), "camera.fx: must be > 0 and finite, got -1");
}

TEST(Camera, RadtanDomain) {
  const Camera euroc = Make(EurocCam0Calibration());
  EXPECT_TRUE(std::isinf(euroc.max_r2()));  // 1 - 0.85 u + 0.37 u^2 has no real root
  Eigen::Vector2d px;
  EXPECT_FALSE(euroc.Project(Eigen::Vector3d(0.1, 0.2, -1.0), &px));
  EXPECT_FALSE(euroc.Project(Eigen::Vector3d(0.1, 0.2, 0.0), &px));
  EXPECT_FALSE(euroc.Project(Eigen::Vector3d(1.0, 0.0, 1e-310), &px));  // r^2 overflows

  // Barrel distortion with k2 = 0: the radial map r (1 + k1 r^2) turns back at r^2 = -1 / (3 k1).
  CameraCalibration c = EurocCam0Calibration();
  c.distortion = {-0.5, 0.0, 0.0, 0.0};
  const Camera barrel = Make(c);
  EXPECT_NEAR(barrel.max_r2(), 2.0 / 3.0, 1e-15);
  EXPECT_FALSE(barrel.Project(Eigen::Vector3d(0.9, 0.0, 1.0), &px));  // r^2 = 0.81 > 2/3
  EXPECT_TRUE(barrel.Project(Eigen::Vector3d(0.8, 0.0, 1.0), &px));
  // The largest distorted radius is sqrt(2/3) (1 - 1/3) = 0.544; a pixel beyond it has no ray.
  Eigen::Vector3d f;
  const Eigen::Vector2d far_px(c.cx + 0.6 * c.fx, c.cy);
  EXPECT_NE(barrel.Unproject(far_px, &f), UnprojectStatus::kOk);
  Eigen::Vector2d und;
  EXPECT_NE(barrel.UndistortPoint(far_px, &und), UnprojectStatus::kOk);
  EXPECT_EQ(und, far_px);
  const Eigen::Vector2d near_px(c.cx + 0.5 * c.fx, c.cy);
  EXPECT_EQ(barrel.Unproject(near_px, &f), UnprojectStatus::kOk);
}

TEST(Camera, EquidistantDomain) {
  const Camera tum = Make(TumViCam0());
  EXPECT_DOUBLE_EQ(tum.max_angle(), kPi);  // g' > 0 on [0, pi] for these coefficients
  Eigen::Vector2d px;
  EXPECT_TRUE(tum.Project(Eigen::Vector3d(0.1, 0.0, -1.0), &px));   // 174 degrees
  EXPECT_FALSE(tum.Project(Eigen::Vector3d(0.0, 0.0, -1.0), &px));  // exactly behind
  EXPECT_FALSE(tum.Project(Eigen::Vector3d(0.0, 0.0, 0.0), &px));
  // A corner is ~109 degrees off the axis: it has a bearing but no normalised coordinates.
  Eigen::Vector3d f;
  ASSERT_EQ(tum.Unproject(Eigen::Vector2d(0, 0), &f), UnprojectStatus::kOk);
  EXPECT_LT(f.z(), 0);
  Eigen::Vector2d m;
  EXPECT_EQ(tum.UnprojectNormalized(Eigen::Vector2d(0, 0), &m), UnprojectStatus::kOutsideDomain);
  EXPECT_FALSE(tum.UndistortedImageBounds().ok());
  // Beyond g(pi) there is no ray at all.
  const Eigen::Vector2d beyond(254.932 + 4.0 * 190.978, 256.897);
  EXPECT_EQ(tum.Unproject(beyond, &f), UnprojectStatus::kOutsideDomain);

  // Coefficients whose g turns back: max_angle is the zero of g' = 1 - 3 th^2 (k1 = -1, others 0).
  CameraCalibration c = TumViCam0();
  c.distortion = {-1.0, 0.0, 0.0, 0.0};
  const Camera folded = Make(c);
  EXPECT_NEAR(folded.max_angle(), 1.0 / std::sqrt(3.0), 1e-12);
  EXPECT_FALSE(folded.Project(Eigen::Vector3d(std::tan(0.6), 0.0, 1.0), &px));
  EXPECT_TRUE(folded.Project(Eigen::Vector3d(std::tan(0.5), 0.0, 1.0), &px));
}

TEST(Camera, Accessors) {
  const Camera cam = Make(EurocCam0Calibration());
  EXPECT_EQ(cam.width(), 752);
  EXPECT_EQ(cam.height(), 480);
  EXPECT_EQ(cam.model(), CameraModelType::kPinholeRadtan);
  const Eigen::Matrix3d K = cam.K();
  EXPECT_EQ(K(0, 0), 458.654);
  EXPECT_EQ(K(1, 2), 248.375);
  EXPECT_TRUE(cam.InImage(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(cam.InImage(Eigen::Vector2d(751, 479)));
  EXPECT_FALSE(cam.InImage(Eigen::Vector2d(751.5, 10)));
  EXPECT_FALSE(cam.InImage(Eigen::Vector2d(5, 10), 8.0));
  EXPECT_EQ(UnprojectStatusName(UnprojectStatus::kNotConverged), "undistortion did not converge");
}

}  // namespace
}  // namespace attslam
