// Timing ORB extraction on a folder of frames, ours and OpenCV's side by side (for `attslam orb` and benchmarks).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "kernels/common/status.h"
#include "kernels/orb/orb_extractor.h"

namespace attslam::frontend {

// Every *.png / *.jpg of `dir`, sorted by name, read as 8-bit grey (io::LoadGrayImage: container verified). An
// error names the file; a folder without images is NotFound.
Result<std::vector<cv::Mat>> LoadImageFolder(const std::filesystem::path& dir);

struct TimingStats {
  double mean_ms = 0, median_ms = 0, min_ms = 0, max_ms = 0;
};
TimingStats Summarize(std::vector<double> samples_ms);

struct OrbProfile {
  std::string name;  // "attslam avx2", "cv::ORB"
  int frames = 0;    // frames timed (frames x repeat)
  TimingStats total;
  // Per stage (ours only; OpenCV does not report stages).
  TimingStats pyramid, fast, distribute, orient, blur, describe;
  double keypoints_mean = 0;
  int keypoints_min = 0, keypoints_max = 0;
  std::vector<double> keypoints_per_level;  // mean per level
};

// One untimed pass over the frames (sizes the buffers), then `repeat` timed passes; one Extract per sample.
Result<OrbProfile> ProfileOrb(kernels::orb::OrbExtractor& extractor, const std::vector<cv::Mat>& frames, int repeat);

// cv::ORB with our settings (features, scale, levels, FAST threshold ini_fast, patch 31; edgeThreshold 31, OpenCV's
// default, which its descriptor needs), Harris ranking as in OpenCV's default.
cv::Ptr<cv::ORB> MakeOpenCvOrb(const kernels::orb::OrbExtractorOptions& options);
// The same protocol as ProfileOrb for detectAndCompute; set cv::setNumThreads(1) before calling for one core.
Result<OrbProfile> ProfileOpenCvOrb(const kernels::orb::OrbExtractorOptions& options,
                                    const std::vector<cv::Mat>& frames, int repeat);

// Both side by side: after one untimed pass of each, `repeat` passes in which every frame goes through our
// extractor and then through cv::ORB::detectAndCompute (so load changes hit both alike), each call timed the same
// way. The acceptance figure is median_pass_ratio: the median over passes of (our median / cv::ORB's median).
// Set cv::setNumThreads(1) before calling for one core.
struct OrbComparison {
  OrbProfile ours, theirs;
  std::vector<double> pass_ratios;
  double median_pass_ratio = 0;
};
Result<OrbComparison> ProfileOrbAgainstOpenCv(kernels::orb::OrbExtractor& extractor, const std::vector<cv::Mat>& frames,
                                              int repeat);

}  // namespace attslam::frontend
