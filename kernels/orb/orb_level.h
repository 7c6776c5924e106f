// One pyramid level of the ORB extractor: its buffers and the stages that run on it (internal to kernels/orb).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/orb/orb_distribute.h"
#include "kernels/orb/orb_extractor.h"
#include "kernels/orb/orb_kernels.h"
#include "kernels/orb/orb_pattern.h"

namespace attslam::kernels::orb {

struct LevelTimes {
  double pyramid_ms = 0, fast_ms = 0, distribute_ms = 0, orient_ms = 0, blur_ms = 0, describe_ms = 0;
};

struct OrbLevel {
  OrbLevelInfo info;
  // The level image: the caller's pixels for level 0, `storage` for the others.
  const std::uint8_t* image = nullptr;
  std::ptrdiff_t stride = 0;
  std::vector<std::uint8_t> storage;
  ResizePlan plan;                   // from the previous level (levels >= 1)
  std::vector<std::int16_t> h_rows;  // two horizontally resampled rows of the previous level

  // Row stride of this level's FAST scores and smoothed image in the thread's LevelScratch.
  std::ptrdiff_t scratch_stride = 0;
  std::vector<int> cell_x, cell_y;  // cell boundaries (detection area), cells = size() - 1
  std::vector<std::uint8_t> column_max, thresholds;
  std::vector<std::uint16_t> xs;
  std::vector<FastCandidate> candidates;

  QuadtreeDistributor distributor;
  std::vector<int> selected;
  std::vector<std::int32_t> xy, moments;
  std::vector<BriefJob> jobs;

  // Results in level pixels, and their descriptors.
  std::vector<Keypoint> keypoints;
  std::vector<std::uint8_t> descriptors;
  LevelTimes times;
};

// The whole-level buffers that only live while a level is processed: one set per thread, shared by the levels
// that thread runs one after the other, so they stay in cache from level to level instead of one cold set per level.
struct LevelScratch {
  std::vector<std::uint8_t> score;    // FAST scores; ProcessLevel zeroes the ring around the detection area
  std::vector<std::uint8_t> blurred;  // the smoothed level
  std::vector<std::uint16_t> blur_tmp;
};

// Sizes every buffer of `level` for info.width x info.height (`previous` is the level above, or nullptr for 0).
void AllocateLevel(const OrbExtractorOptions& options, const OrbLevel* previous, OrbLevel* level);
// Sizes `scratch` for levels up to width x height (level 0's size).
void AllocateScratch(int width, int height, LevelScratch* scratch);
// Resamples `previous` into level->storage.
void ResizeLevel(const OrbKernels& k, const OrbLevel& previous, OrbLevel* level);
// FAST, distribution, orientation, smoothing and descriptors of one level; fills keypoints (level-0 coordinates)
// and descriptors, and level->times except pyramid_ms.
void ProcessLevel(const OrbKernels& k, const OrbExtractorOptions& options, LevelScratch* scratch, OrbLevel* level);

}  // namespace attslam::kernels::orb
