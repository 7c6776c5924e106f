// ORB extraction as ORB-SLAM does it, on SIMD kernels: pyramid, FAST-9 per cell with an adaptive threshold,
// quadtree distribution, intensity-centroid orientation, Gaussian smoothing and 256-bit rBRIEF.
//
// Per level l (scale s_l = scale_factor^l, size round(W / s_l) x round(H / s_l), resampled from level l-1):
//   1. FAST-9 scores over [e, w - e) x [e, h - e), e = edge_threshold. The area is cut into cells of about
//      cell_size px (ORB-SLAM's grid); a cell uses ini_fast, or min_fast where no pixel of the cell scores above
//      ini_fast. A corner is a pixel whose score is above its cell's threshold and strictly above the thresholded
//      scores of its 8 neighbours (non-maximum suppression across cell borders too).
//   2. The quadtree (orb_distribute.h) keeps the strongest corner per region, where the level's budget n_l follows
//      ORB-SLAM's geometric series: n_0 = N (1 - 1/s) / (1 - (1/s)^L), n_l = n_0 / s^l rounded, the last level
//      taking the remainder. The tree is split into regions_per_feature * n_l regions and the n_l strongest region
//      winners are kept: with exactly n_l regions (ORB-SLAM) every region must yield a corner, so untextured regions
//      contribute corners at the fallback threshold that rarely match; twice as many regions still spreads the
//      corners (on fountain-P11 they occupy 45% of the 30 px cells, cv::ORB's 26%) and lets weak regions lose to
//      strong ones (epipolar-consistent matches +17%, see tests/frontend/orb_quality_test.cc).
//   3. Orientation: atan2(m01, m10) of the intensity moments over the circular 31 px patch.
//   4. The level is smoothed with a 7x7 Gaussian (sigma 2) and the 256 tests of the ORB pattern, rotated by the
//      orientation, give the descriptor.
// Differences from ORB-SLAM2, all deliberate: the region oversubscription of step 2; the border edge_threshold = 31
// of cv::ORB and the ORB paper (ORB-SLAM: 19; a band that adjacent views often do not share); integer fixed-point
// resampling, smoothing and pattern rotation (so SIMD paths match the reference bit for bit); NMS is done once over the
// level instead of per cell; the cell fallback looks at the scores rather than at the corners that survive NMS; the
// quadtree stops only when no node can be split (ORB-SLAM also stops when a round changes nothing) and breaks ties by
// position; level coordinates map to level 0 through pixel centres, (x + 0.5) s - 0.5 (ORB-SLAM: x s); the descriptor
// is steered by the centroid direction (m10, m01) / |m| rather than by cos and sin of the rounded angle.
//
// All buffers belong to the extractor and are sized on the first frame of a given size: later frames of that
// size do not allocate. An extractor is used by one thread at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/common/status.h"

namespace attslam::kernels::orb {

// An 8-bit single-channel image that the caller owns for the duration of a call.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;  // bytes from one row to the next, >= width
};

struct OrbExtractorOptions {
  int features = 1000;        // total over the levels
  float scale_factor = 1.2f;  // between consecutive levels, in (1, 2]
  int levels = 8;             // 1..16
  int ini_fast = 20;          // FAST threshold of a cell ...
  int min_fast = 7;           // ... and its fallback where nothing scores above ini_fast
  int edge_threshold = 31;    // no keypoint closer than this to a level's border; >= 19 keeps every sample inside
  int patch_size = 31;        // the rBRIEF pattern and orientation patch are defined for 31 only
  int cell_size = 30;         // FAST grid cell, px
  bool two_threads = false;   // split the levels over the caller's thread and one worker
  // Quadtree regions per kept corner, in [1, 8] (step 2 above); 1 is ORB-SLAM's quadtree.
  float regions_per_feature = 2.0f;

  // Ok, or InvalidArgument naming the first field out of range and its accepted range.
  Status Validate() const;
};

struct Keypoint {
  float x = 0.0f, y = 0.0f;  // level-0 pixels: (level pixel + 0.5) s_l - 0.5, the pyramid's pixel-centre mapping
  float size = 0.0f;         // patch diameter in level-0 pixels: patch_size * scale_factor^level
  float angle = 0.0f;        // degrees in [0, 360), image axes (x right, y down)
  float response = 0.0f;     // FAST-9 score
  int level = 0;
};

// Wall time of each stage in milliseconds, summed over levels (with two threads: over both threads).
struct OrbStageTimings {
  double pyramid_ms = 0.0;
  double fast_ms = 0.0;  // scores, cell thresholds and non-maximum suppression
  double distribute_ms = 0.0;
  double orient_ms = 0.0;
  double blur_ms = 0.0;
  double describe_ms = 0.0;
  double total_ms = 0.0;  // the whole Extract call
};

struct OrbFeatures {
  std::vector<Keypoint> keypoints;        // level by level, row-major within a level
  std::vector<std::uint8_t> descriptors;  // 32 bytes per keypoint, in the same order
  OrbStageTimings timings;

  std::size_t size() const { return keypoints.size(); }
  const std::uint8_t* descriptor(std::size_t i) const { return descriptors.data() + 32 * i; }
};

// Geometry of one pyramid level for the current image size.
struct OrbLevelInfo {
  int width = 0, height = 0;
  float scale = 1.0f;  // level-0 pixels per level pixel
  int budget = 0;      // n_l
  bool used = false;   // false when the level is smaller than 2 * edge_threshold + 1 (it then yields nothing)
};

class OrbExtractor {
 public:
  // Validates the options and that this CPU runs `isa` (Unsupported otherwise).
  static Result<std::unique_ptr<OrbExtractor>> Create(const OrbExtractorOptions& options, Isa isa);
  ~OrbExtractor();
  OrbExtractor(const OrbExtractor&) = delete;
  OrbExtractor& operator=(const OrbExtractor&) = delete;

  // Replaces *out with the features of `image`. InvalidArgument for a null image, a stride below the width, or an
  // image smaller than 2 * edge_threshold + 1 in either direction (the patch border); *out is then cleared.
  Status Extract(const ImageView& image, OrbFeatures* out);

  const OrbExtractorOptions& options() const;
  Isa isa() const;
  // The levels of the last image size seen (empty before the first Extract).
  std::vector<OrbLevelInfo> Levels() const;

 private:
  struct Impl;
  explicit OrbExtractor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The checks Extract makes on an image, for callers that want to report them before extracting.
Status ValidateOrbImage(const ImageView& image, const OrbExtractorOptions& options);

// n_l of ORB-SLAM's geometric series (see above), for `levels` levels.
std::vector<int> OrbFeaturesPerLevel(int features, float scale_factor, int levels);

}  // namespace attslam::kernels::orb
