// Monocular two-view initialisation, as ORB-SLAM2's Initializer (Mur-Artal et al., T-RO 2015, section IV).
//
// From matched undistorted pixels of a reference frame (1) and a current frame (2):
//   1. RANSAC a homography H21 (x2~ ~ H21 x1~, normalised DLT) and a fundamental matrix F21
//      (x2~^T F21 x1~ = 0, Hartley-normalised 8-point) on the same seeded 8-point sets, concurrently.
//   2. Score each by symmetric transfer: per side, S += th - chi^2 for chi^2 = d^2 / sigma^2 below the 95% chi^2
//      threshold (H: d = transfer error, 2 dof, th 5.991; F: d = distance to the epipolar line, 1 dof, inlier below
//      3.841, scored with 5.991 so both models earn the same per-inlier reward).
//   3. Choose H when R_H = S_H / (S_H + S_F) > 0.50 (planar or low-parallax scenes), F at or below 0.40, and in
//      between F first, then H if F's reconstruction fails (see TwoViewOptions::h_score_ratio).
//   4. Decompose: H into Faugeras' 8 (R, t) solutions, F via E21 = K^T F21 K into 4. Triangulate the inliers under
//      each and keep the hypothesis that clearly wins on points in front of both cameras with small reprojection
//      error, if it has enough of them and enough parallax.
// A failure to initialise (too few matches, no clear winner, low parallax) is not an error: the result has
// model kNone and a message; the caller tries again with a later frame.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/core/lie.h"

namespace attslam::geometry {

// The parallax of a reconstruction (TwoViewResult::parallax_deg) is the angle at this rank of the descending
// parallax angles of its points, the 51st largest (ORB-SLAM's CheckRT: 50).
inline constexpr std::size_t kTwoViewParallaxRank = 50;

struct TwoViewOptions {
  int ransac_iterations = 200;    // ORB-SLAM's mMaxIterations; one 8-point set per iteration, shared by H and F
  double sigma = 1.0;             // px, keypoint noise of level 0
  double min_parallax_deg = 1.0;  // of the reconstruction (see TwoViewResult::parallax_deg)
  int min_triangulated = 50;      // good points the winning hypothesis needs (and > 90% of the model's inliers)
  // R_H = S_H / (S_H + S_F). Above h_score_ratio H is reconstructed, at or below f_first_ratio F; in between
  // (both models fit about equally) F is tried first and H when F fails. ORB-SLAM2 has one threshold, 0.40,
  // ORB-SLAM3 0.50, neither with a second try. Measured on the shared renderer's EuRoC-like rooms: while the camera
  // starts moving R_H is 0.44 to 0.49; with H there its 8 hypotheses stay ambiguous and initialisation waits 5 to
  // 12 s, while F reconstructs at once (and MH_04 seed 2 no longer starts from an H map whose scale later breaks);
  // a planar scene has R_H near 0.48 too, but there F fails (too few points triangulate) and H then succeeds.
  double h_score_ratio = 0.50;
  double f_first_ratio = 0.40;
  bool parallel = true;           // estimate H and F concurrently (the result does not depend on it)
  // Re-fit each RANSAC winner linearly on all its inliers while its score improves (not in ORB-SLAM2, which
  // keeps the 8-point model; false reproduces it). Cuts the pose error about threefold at 0.5 px noise.
  bool refit_inliers = true;
  std::uint64_t seed = 0;  // std::mt19937_64 seed of the 8-point sets; same seed, same result

  Status Validate() const;
};

struct TwoViewMatch {
  int i1;  // index into kp1
  int i2;  // index into kp2
};

enum class TwoViewModel { kNone, kHomography, kFundamental };

std::string_view TwoViewModelName(TwoViewModel model);

// Why a solve made no reconstruction (TwoViewResult::failure), for per-frame tables of why initialisation waits.
enum class TwoViewFailure {
  kNone,                // it succeeded
  kTooFewMatches,       // fewer than 8
  kNoInliers,           // neither model has an inlier
  kPureRotation,        // H chosen, K^-1 H K has two equal singular values
  kNoTriangulation,     // no hypothesis triangulates a point
  kTooFewTriangulated,  // the best hypothesis triangulates too few of the inliers (or fewer than the minimum)
  kAmbiguous,           // a second hypothesis comes too close to the best (low parallax, or points near a plane)
  kLowParallax,         // the best hypothesis is clear and well triangulated but its parallax is below the minimum
};
// "none", "too_few_matches", "no_inliers", "pure_rotation", "no_triangulation", "too_few_triangulated",
// "ambiguous", "low_parallax"
std::string_view TwoViewFailureName(TwoViewFailure failure);

struct TwoViewResult {
  TwoViewModel model = TwoViewModel::kNone;
  double score_h = 0.0;  // S_H and S_F of the best RANSAC hypotheses (0 when fewer than 8 matches)
  double score_f = 0.0;
  SE3d T_c2_c1;  // |t| = 1 (arbitrary monocular scale); identity when model == kNone
  // One per match, camera-1 frame, in the scale of T_c2_c1; meaningful where triangulated[i], zero elsewhere.
  std::vector<Eigen::Vector3d> points_c1;
  // Per match: an inlier of the chosen model, triangulated in front of both cameras, reprojecting within
  // 2 sigma (squared error < 4 sigma^2, ORB-SLAM's CheckRT) in both images, with a parallax above ~0.36 deg.
  std::vector<bool> triangulated;
  int num_triangulated = 0;  // count of triangulated
  // ORB-SLAM's parallax of a reconstruction: the 51st largest parallax angle among its good points (the largest
  // when there are fewer). On failure, that of the best hypothesis tried (0 if none was).
  double parallax_deg = 0.0;
  TwoViewFailure failure = TwoViewFailure::kNone;  // why it failed (when model == kNone) ...
  std::string message;                             // ... and in words, with the figures
};

// K: the 3x3 camera matrix shared by both frames (invertible). kp1, kp2: undistorted pixels. Errors (Status) only
// for bad input: invalid options, K not invertible or not finite, a match index out of range, a non-finite
// matched keypoint.
Result<TwoViewResult> InitializeTwoView(const TwoViewOptions& options, const Eigen::Matrix3d& K,
                                        std::span<const Eigen::Vector2d> kp1, std::span<const Eigen::Vector2d> kp2,
                                        std::span<const TwoViewMatch> matches);

}  // namespace attslam::geometry
