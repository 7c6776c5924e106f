// Descriptor matching with geometric gates, as ORB-SLAM's ORBmatcher: every search compares 256-bit ORB
// descriptors with the Hamming kernels of kernels/orb, and each one restricts candidates by where the feature can be.
//
// Conventions shared by every search:
//   * distances are Hamming distances in bits (0..256);  kHighThreshold = 100 (ORB-SLAM's TH_HIGH) for
//     projection searches, kLowThreshold = 50 (TH_LOW) where a wrong match costs more (initialisation,
//     triangulation, fusion);
//   * the ratio test compares the best to the second-best candidate distance: best < ratio * second;
//   * the orientation check bins the angle difference (keypoint angle in the query image minus the reference
//     angle; f2 minus f1 in the two-frame searches) into 12 bins of 30 degrees, bin b centred on 30 b degrees, and
//     keeps only matches in the three most populated bins (ORB-SLAM's ComputeThreeMaxima: the second and third
//     only when they hold at least 10% of the first). ORB-SLAM's code scales by 1/30 per degree, so it bins by 30
//     degrees whatever HISTO_LENGTH says; we keep that width, which tolerates the orientation noise of real
//     keypoints (12-degree bins dropped a third of the initialisation matches on fast-moving frames);
//   * positions are undistorted pixels (FrameFeatures::undistorted), levels the pyramid levels of the keypoints.
// A Matcher holds only scratch buffers and the Hamming kernels: one per thread, reused from call to call.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "kernels/orb/hamming.h"
#include "runtime/frontend/frame_features.h"

namespace attslam::matching {

inline constexpr int kHighThreshold = 100;
inline constexpr int kLowThreshold = 50;
inline constexpr int kNoMatch = -1;

// A reference feature predicted to appear near `uv` in the query image: a map point projected with a pose
// guess, or a keypoint of another frame.
struct ProjectedFeature {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // predicted undistorted pixel in the query image
  double radius = 0.0;                           // search window half-size, px (max-norm, FeaturesInArea)
  int min_level = 0;                             // accepted keypoint levels in the query image
  int max_level = -1;                            // < 0: any
  const std::uint8_t* descriptor = nullptr;      // 32 bytes, owned by the caller for the duration of the call
  float angle = -1.0f;                           // reference keypoint angle (degrees) for the orientation
                                                 // check; < 0 when there is none (map points)
  int predicted_level = -1;                      // the caller's scale prediction (it chose radius and the
                                                 // level range from it); informational, the search reads
                                                 // min_level / max_level
};

struct ProjectionSearchOptions {
  int max_distance = kHighThreshold;
  double ratio = 0.8;                 // ORB-SLAM: 0.8 local map; its last-frame search has no ratio test: any
                                      // ratio > 1 turns it off (best <= second always)
  bool ratio_only_same_level = true;  // ORB-SLAM's local-map rule: the ratio test applies only when the best two
                                      // candidates are at the same level
  bool check_orientation = false;     // references with angle < 0 neither vote nor get removed
};

struct FuseCandidate {
  Eigen::Vector3d p_c = Eigen::Vector3d::Zero();  // the point in the query camera's frame (z > 0); not read by
                                                  // the monocular search
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();   // its projection, undistorted pixels
  double radius = 0.0;
  int predicted_level = 0;  // candidates at predicted_level - 1 .. predicted_level
  const std::uint8_t* descriptor = nullptr;
};

class Matcher {
 public:
  explicit Matcher(kernels::orb::HammingKernels hamming);  // SelectHammingKernels(isa)

  // Initialisation matching of frame 1 (reference) to frame 2: every level-0 keypoint of f1 is searched among
  // f2's level-0 keypoints within `window` px of prev_matched[i] (the last position it was matched at; initially
  // its own position). Distance <= kLowThreshold, ratio `ratio` (ORB-SLAM: 0.9), one-to-one (a better match for
  // an f2 keypoint replaces the previous one), orientation check. *matches12 gets, per f1 keypoint, its f2 index
  // or kNoMatch; prev_matched is updated to the matched positions. Returns the number of matches.
  int SearchForInitialization(const frontend::FrameFeatures& f1, const frontend::FrameFeatures& f2,
                              std::vector<Eigen::Vector2d>* prev_matched, double window, double ratio,
                              std::vector<int>* matches12);

  // Projection search: for each reference feature r, the best keypoint k of `query` in its window whose
  // (*keypoint_to_ref)[k] is kNoMatch, with distance <= options.max_distance and passing the ratio test;
  // (*keypoint_to_ref)[k] = r then. Matches failing the orientation check are undone. Keypoints already matched
  // on entry stay untouched. Returns the number of new matches.
  int SearchByProjection(const frontend::FrameFeatures& query, std::span<const ProjectedFeature> refs,
                         const ProjectionSearchOptions& options, std::vector<int>* keypoint_to_ref);

  // Triangulation matching between keyframes 1 and 2 with F21 (x2' F21 x1 = 0, undistorted pixels): pairs of
  // keypoints (i1, i2) with use1[i1] and use2[i2] (the ones without a map point), distance <= kLowThreshold, x2
  // within 3.84 sigma2(level2) px^2 of the epipolar line of x1 (ORB-SLAM's CheckDistEpipolarLine), and x2 farther
  // than 10 * scale(level2) px from the epipole e2 (when the epipole lies in the image; epipole2 = nullptr when it
  // does not). Each i2 is used at most once (best distance wins), orientation check. Appends to *pairs.
  // ratio < 1 adds a ratio test along the line: the best distance must be below ratio x the distance of every
  // other candidate on the line that lies more than 3 scale(level) px from it (a twin in a repeated texture, which
  // would triangulate at a wrong depth); 1 is ORB-SLAM's search without it.
  int SearchForTriangulation(const frontend::FrameFeatures& f1, const frontend::FrameFeatures& f2,
                             const Eigen::Matrix3d& F21, const Eigen::Vector2d* epipole2,
                             const frontend::ScalePyramid& pyramid, std::span<const std::uint8_t> use1,
                             std::span<const std::uint8_t> use2, std::vector<std::pair<int, int>>* pairs,
                             double ratio = 1.0);

  // Fusion search: for each candidate the keypoint of `query` in its window, at levels predicted_level - 1 ..
  // predicted_level, with the smallest descriptor distance <= kLowThreshold among those whose reprojection
  // error passes chi^2 = |uv - x|^2 / sigma2(level) <= 5.991. (*best)[c] = keypoint index or kNoMatch.
  void FuseSearch(const frontend::FrameFeatures& query, const frontend::ScalePyramid& pyramid,
                  std::span<const FuseCandidate> candidates, std::vector<int>* best);

  std::uint32_t Distance(const std::uint8_t* a, const std::uint8_t* b) const { return hamming_.one(a, b); }

 private:
  // 30-degree bins: ORB-SLAM declares HISTO_LENGTH = 30 but bins with factor 1/30 per degree, so its histogram
  // has 12 bins of 30 degrees. Narrower bins cut true matches whose orientation is noisy (measured: a third of
  // the initialisation matches on fast-moving frames).
  static constexpr int kRotationBins = 12;

  // Keeps the entries of rot_hist_ in the three most populated bins and calls undo(entry) for every other entry;
  // returns how many were undone.
  template <typename Undo>
  int ApplyOrientationCheck(Undo undo);
  void ClearRotationHistogram();

  kernels::orb::HammingKernels hamming_;
  std::vector<int> area_;                                 // FeaturesInArea output
  std::vector<int> distances_;                            // per query keypoint: best distance so far
  std::vector<int> matched_;                              // per query keypoint: the reference it is matched to
  std::vector<int> matches12_;                            // SearchForTriangulation: per f1 keypoint, its f2 match
  std::array<std::vector<int>, kRotationBins> rot_hist_;  // orientation histogram: matches per bin
  // SearchForTriangulation's usable f2 keypoints, structure of arrays so the epipolar gate vectorises: index,
  // position and squared-distance threshold 3.84 sigma2(level).
  std::vector<int> cand_index_;
  std::vector<float> cand_x_, cand_y_, cand_max_d2_;
  std::vector<std::pair<int, int>> line_candidates_;  // (distance, i2) on one epipolar line, for the ratio test
};

// The most distinctive descriptor of a set: the one with the least median distance to the others (ORB-SLAM's
// ComputeDistinctiveDescriptors). `descriptors` holds 32-byte rows; returns the row index (0 for one row, kNoMatch
// for none). *scratch grows to n (n + 1) ints.
int MostDistinctiveDescriptor(const Matcher& matcher, std::span<const std::uint8_t* const> descriptors,
                              std::vector<int>* scratch);

}  // namespace attslam::matching
