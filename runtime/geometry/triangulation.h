// Small multi-view geometry helpers: linear triangulation, the fundamental matrix of two posed cameras, epipolar
// distances and parallax. Used by the two-view initialisation and by local mapping (new map points between
// keyframes).
//
// Conventions: pixels x are inhomogeneous 2-vectors; x~ = (x, 1). A projection matrix P (3x4) maps a homogeneous
// point to x~ up to scale: P = K [R | t] for pixels, or [R | t] for normalised coordinates.
#pragma once

#include <Eigen/Core>

#include "runtime/core/lie.h"

namespace attslam::geometry {

// Linear (DLT) triangulation as ORB-SLAM's Triangulate: each view gives two rows of A X~ = 0,
//   x P.row(2) - P.row(0),  y P.row(2) - P.row(1),
// and X~ is the right singular vector of the 4x4 A with the smallest singular value. No cheirality check.
// False (X untouched) when the homogeneous w is ~0 relative to |X~| (a point at infinity: parallel rays) or the
// result is not finite.
bool TriangulateDlt(const Matrix34d& P1, const Matrix34d& P2, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                    Eigen::Vector3d* X);

// F21 with x2~^T F21 x1~ = 0 for the pixels x1, x2 of one point in cameras 1 and 2 (world -> camera poses):
//   T_c2_c1 = T_c2_w T_c1_w^-1 = (R21, t21),  E21 = [t21]x R21,  F21 = K2^-T E21 K1^-1.
// K1 and K2 must be invertible. Zero when the camera centres coincide.
Eigen::Matrix3d FundamentalFromPoses(const SE3d& T_c1_w, const SE3d& T_c2_w, const Eigen::Matrix3d& K1,
                                     const Eigen::Matrix3d& K2);

// Squared distance (pixels^2) of x2 to the epipolar line l2 = F21 x1~ in image 2: (x2~^T l2)^2 / (l2_0^2 + l2_1^2).
// +inf when the line is undefined (l2_0 = l2_1 = 0: x1 at the epipole, or F21 = 0).
double EpipolarLineDistanceSquared(const Eigen::Matrix3d& F21, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2);

// Sampson distance (pixels^2), the first-order geometric error of the pair under F21:
//   (x2~^T F21 x1~)^2 / ((F21 x1~)_0^2 + (F21 x1~)_1^2 + (F21^T x2~)_0^2 + (F21^T x2~)_1^2).
// It is at most EpipolarLineDistanceSquared and shares the error between both images; +inf when the
// denominator is 0.
double SampsonDistanceSquared(const Eigen::Matrix3d& F21, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2);

// Cosine of the parallax angle at X between the rays from the camera centres c1 and c2 (all in one frame):
//   (X - c1) . (X - c2) / (|X - c1| |X - c2|).  1 for parallel rays; 1 (no parallax) when X is at a centre.
double ParallaxCosine(const Eigen::Vector3d& X, const Eigen::Vector3d& c1, const Eigen::Vector3d& c2);

}  // namespace attslam::geometry
