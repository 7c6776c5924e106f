#include "runtime/synth/realism.h"

#include <algorithm>

namespace attslam::synth {

OrbFrameStats MeasureOrbFrame(cv::ORB& orb, const cv::Mat& image, int grid_cols, int grid_rows) {
  std::vector<cv::KeyPoint> kps;
  orb.detect(image, kps);
  std::vector<char> hit(static_cast<std::size_t>(grid_cols * grid_rows), 0);
  for (const cv::KeyPoint& k : kps) {
    const int cx = std::clamp(static_cast<int>(k.pt.x * grid_cols / image.cols), 0, grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(k.pt.y * grid_rows / image.rows), 0, grid_rows - 1);
    hit[static_cast<std::size_t>(cy * grid_cols + cx)] = 1;
  }
  OrbFrameStats s;
  s.keypoints = static_cast<int>(kps.size());
  s.grid_coverage = static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / static_cast<double>(hit.size());
  return s;
}

OrbSequenceStats Summarise(const std::vector<OrbFrameStats>& frames, int min_keypoints, double min_coverage) {
  OrbSequenceStats s;
  s.frames = static_cast<int>(frames.size());
  if (frames.empty()) return s;
  std::vector<int> counts;
  int covered = 0;
  double coverage_sum = 0;
  s.min_keypoints = frames.front().keypoints;
  for (const OrbFrameStats& f : frames) {
    counts.push_back(f.keypoints);
    s.min_keypoints = std::min(s.min_keypoints, f.keypoints);
    if (f.keypoints < min_keypoints) continue;
    ++s.frames_with_enough;
    coverage_sum += f.grid_coverage;
    if (f.grid_coverage >= min_coverage) ++covered;
  }
  std::nth_element(counts.begin(), counts.begin() + counts.size() / 2, counts.end());
  s.median_keypoints = counts[counts.size() / 2];
  s.fraction_with_enough = static_cast<double>(s.frames_with_enough) / s.frames;
  if (s.frames_with_enough > 0) {
    s.mean_coverage_of_enough = coverage_sum / s.frames_with_enough;
    s.fraction_covered_of_enough = static_cast<double>(covered) / s.frames_with_enough;
  }
  return s;
}

}  // namespace attslam::synth
