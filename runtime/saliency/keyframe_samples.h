// A few keyframes' saliency maps kept for the run report (`attslam report`): `count` of them, spread evenly over
// the run, though the run's length is not known while it runs.
//
// The rule: keep every stride-th keyframe offered (stride 1 at first) in at most 2 * count slots; when the slots are
// full, drop every other kept one and double the stride. At any time the kept keyframes are thus every stride-th
// of those offered so far, so Picked() can take `count` of them evenly from the first to the last. The slots copy
// into buffers they keep, so once each slot has held a frame of the sequence's size, Offer allocates nothing (it
// may run on the tracking thread, synchronous mode, and on the saliency stage's thread).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace attslam::saliency {

struct KeyframeSaliencySample {
  std::int64_t frame_index = -1;
  cv::Mat image;  // the frame, as tracked (CV_8UC1)
  cv::Mat map;    // its saliency map (CV_8UC1, the frame's size)
};

class KeyframeSaliencySamples {
 public:
  explicit KeyframeSaliencySamples(int count = 6);

  // A keyframe, with its own frame's map. Offers must come in increasing frame order (a repeat is ignored).
  void Offer(std::int64_t frame_index, const cv::Mat& image, const cv::Mat& map);
  // Up to `count` samples, in frame order, evenly spread over those kept (first and last included).
  std::vector<KeyframeSaliencySample> Picked() const;
  std::int64_t offered() const { return offered_; }

 private:
  int count_;
  std::vector<KeyframeSaliencySample> slots_;  // 2 * count_, the first kept_ in use, in frame order
  int kept_ = 0;
  std::int64_t stride_ = 1;
  std::int64_t offered_ = 0;  // keyframes offered so far; the next one is number offered_
};

// The map over the image for a person to look at: the image in grey, the map in the JET colour map (blue low, red
// high) blended at `alpha`, as a BGR image.
cv::Mat SaliencyOverlay(const cv::Mat& image, const cv::Mat& map, double alpha = 0.5);

}  // namespace attslam::saliency
