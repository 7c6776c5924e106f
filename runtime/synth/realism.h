// How ORB-friendly a rendered sequence is: keypoints per frame and how evenly they cover the image. These are
// the figures that make a synthetic sequence a fair stand-in for EuRoC (real V1_01 frames give cv::ORB its full
// 1000 keypoints spread over the image).
#pragma once

#include <vector>

#include <opencv2/features2d.hpp>

namespace attslam::synth {

struct OrbFrameStats {
  int keypoints = 0;
  double grid_coverage = 0;  // fraction of the cells of a cols x rows grid holding at least one keypoint
};

OrbFrameStats MeasureOrbFrame(cv::ORB& orb, const cv::Mat& image, int grid_cols = 8, int grid_rows = 6);

struct OrbSequenceStats {
  int frames = 0;
  int frames_with_enough = 0;             // keypoints >= min_keypoints
  double fraction_with_enough = 0;
  double mean_coverage_of_enough = 0;     // over the frames with enough keypoints
  double fraction_covered_of_enough = 0;  // of those, the fraction with coverage >= min_coverage
  int min_keypoints = 0;
  double median_keypoints = 0;
};

OrbSequenceStats Summarise(const std::vector<OrbFrameStats>& frames, int min_keypoints, double min_coverage);

}  // namespace attslam::synth
