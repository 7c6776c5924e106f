// New-point triangulation, ORB-SLAM's CreateNewMapPoints for a monocular camera: the new keyframe's keypoints
// without a point are matched along epipolar lines with its best covisible keyframes and triangulated.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "kernels/common/isa.h"
#include "runtime/core/camera.h"
#include "runtime/core/lie.h"
#include "runtime/frontend/frame_features.h"
#include "runtime/map/map_types.h"
#include "runtime/mapping/point_refresh.h"
#include "runtime/mapping/recent_points.h"
#include "runtime/matching/matcher.h"

namespace attslam::mapping {

// A keyframe as triangulation reads it: its features and pose, and what the checks derive from the pose once.
struct TriangulationView {
  const frontend::FrameFeatures* features = nullptr;
  SE3d T_c_w;
  Eigen::Matrix3d R_c_w;
  Eigen::Vector3d centre;  // camera centre in the world
  Matrix34d P;             // [R | t], for the DLT in normalised coordinates
  static TriangulationView Of(const map::KeyFrame& kf);
};

// Why a match gave no point, in the order of the checks.
enum class TriangulationVerdict {
  kOk,
  kLowParallax,   // cos(parallax of the two rays) not in (0, 0.9998) (ORB-SLAM's monocular gate, ~1.15 degrees)
  kNoSolution,    // the DLT failed (rays parallel, point at infinity)
  kBehindCamera,  // depth <= 0 in either camera
  kReprojection,  // |pi(X) - u|^2 > 5.991 sigma^2(level) in either image (chi^2, 2 DoF, 95 %)
  kScale,         // distance ratio and octave ratio disagree by more than 1.5 x the scale factor
};
struct TriangulatedPoint {
  TriangulationVerdict verdict = TriangulationVerdict::kOk;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  // valid when verdict == kOk
};

class PointTriangulator {
 public:
  static constexpr double kChi2Mono = 5.991;      // 2 DoF, 95 %
  static constexpr double kMinCosParallax = 0.0;  // exclusive
  static constexpr double kMaxCosParallax = 0.9998;

  // ratio: of the epipolar search's ratio test (1: off); min_baseline_depth_ratio: the least baseline / median
  // depth of a keyframe pair (ORB-SLAM: 0.01).
  PointTriangulator(const Camera& camera, const frontend::ScalePyramid& pyramid, kernels::Isa isa, int neighbours,
                    double ratio = 1.0, double min_baseline_depth_ratio = 0.01);

  // For kf and each of its best `neighbours` covisible keyframes kf2 (by descending weight) with baseline / median
  // depth of kf2 >= min_baseline_depth_ratio: the epipolar search between keypoints of kf and kf2 that have no
  // point (matching::Matcher::SearchForTriangulation with the ratio test, and kf2's epipole when camera 1 is in
  // front of it), then Check() of each match whose kf keypoint got no point from an earlier neighbour. Each point
  // that passes is added to *map, observed by both keyframes, refreshed, and put on probation in *recent. Returns
  // the number created.
  int Run(map::KeyFrame* kf, PointRefresher* refresher, map::Map* map, RecentPoints* recent);

  // The checks of one match (keypoint i1 of v1, i2 of v2), with the rays r_k = R_k^T K^-1 u_k~:
  //   cos = r1 . r2 / (|r1| |r2|) in (0, 0.9998);  X = DLT([R1|t1], [R2|t2], K^-1 u1~, K^-1 u2~);
  //   z_k(X) > 0;  |pi_k(X) - u_k|^2 <= 5.991 s^(2 l_k);
  //   with d_k = |X - O_k| > 0 and ratio = d2 / d1: ratio * 1.5 s >= s^l1 / s^l2 and ratio <= s^l1 / s^l2 * 1.5 s.
  TriangulatedPoint Check(const TriangulationView& v1, int i1, const TriangulationView& v2, int i2) const;

 private:
  Camera camera_;
  Eigen::Matrix3d K_, K_inv_;
  frontend::ScalePyramid pyramid_;
  matching::Matcher matcher_;
  int neighbours_;
  double ratio_;
  double min_baseline_depth_ratio_;
  // Scratch, reused across keyframes.
  std::vector<std::uint8_t> use1_, use2_;
  std::vector<std::pair<int, int>> pairs_;
};

}  // namespace attslam::mapping
