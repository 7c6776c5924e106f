#include "runtime/geometry/triangulation.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace attslam::geometry {
namespace {

// |w| / |X~| below this is a point at infinity: its Euclidean coordinates would exceed 1e12 times the scale of P.
constexpr double kMinHomogeneousW = 1e-12;

}  // namespace

bool TriangulateDlt(const Matrix34d& P1, const Matrix34d& P2, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                    Eigen::Vector3d* X) {
  // x ~ P X~  <=>  x (P.row(2) X~) = P.row(0) X~  and  y (P.row(2) X~) = P.row(1) X~.
  Eigen::Matrix4d A;
  A.row(0) = x1.x() * P1.row(2) - P1.row(0);
  A.row(1) = x1.y() * P1.row(2) - P1.row(1);
  A.row(2) = x2.x() * P2.row(2) - P2.row(0);
  A.row(3) = x2.y() * P2.row(2) - P2.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d Xh = svd.matrixV().col(3);  // unit norm
  if (!Xh.allFinite() || !(std::abs(Xh.w()) > kMinHomogeneousW)) return false;
  const Eigen::Vector3d p = Xh.head<3>() / Xh.w();
  if (!p.allFinite()) return false;
  *X = p;
  return true;
}

Eigen::Matrix3d FundamentalFromPoses(const SE3d& T_c1_w, const SE3d& T_c2_w, const Eigen::Matrix3d& K1,
                                     const Eigen::Matrix3d& K2) {
  const SE3d T_c2_c1 = T_c2_w * T_c1_w.inverse();
  // X2 = R21 X1 + t21, so t21 x X2 = t21 x R21 X1 and X2 . (t21 x R21 X1) = 0: X2^T E21 X1 = 0 with E21 = [t21]x R21.
  const Eigen::Matrix3d E21 = Hat(T_c2_c1.translation()) * T_c2_c1.rotation();
  return K2.inverse().transpose() * E21 * K1.inverse();
}

double EpipolarLineDistanceSquared(const Eigen::Matrix3d& F21, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  const Eigen::Vector3d l2 = F21 * x1.homogeneous();
  const double den = l2.head<2>().squaredNorm();
  if (!(den > 0.0)) return std::numeric_limits<double>::infinity();
  const double num = x2.homogeneous().dot(l2);
  return num * num / den;
}

double SampsonDistanceSquared(const Eigen::Matrix3d& F21, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  const Eigen::Vector3d l2 = F21 * x1.homogeneous();              // epipolar line of x1 in image 2
  const Eigen::Vector3d l1 = F21.transpose() * x2.homogeneous();  // epipolar line of x2 in image 1
  const double den = l2.head<2>().squaredNorm() + l1.head<2>().squaredNorm();
  if (!(den > 0.0)) return std::numeric_limits<double>::infinity();
  const double num = x2.homogeneous().dot(l2);
  return num * num / den;
}

double ParallaxCosine(const Eigen::Vector3d& X, const Eigen::Vector3d& c1, const Eigen::Vector3d& c2) {
  const Eigen::Vector3d r1 = X - c1;
  const Eigen::Vector3d r2 = X - c2;
  const double n = r1.norm() * r2.norm();
  if (!(n > 0.0)) return 1.0;
  return r1.dot(r2) / n;
}

}  // namespace attslam::geometry
