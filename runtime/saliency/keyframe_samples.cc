#include "runtime/saliency/keyframe_samples.h"

#include <algorithm>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "kernels/common/status.h"

namespace attslam::saliency {

KeyframeSaliencySamples::KeyframeSaliencySamples(int count) : count_(std::max(count, 1)) {
  slots_.resize(static_cast<std::size_t>(2 * count_));
}

void KeyframeSaliencySamples::Offer(std::int64_t frame_index, const cv::Mat& image, const cv::Mat& map) {
  if (kept_ > 0 && frame_index <= slots_[static_cast<std::size_t>(kept_ - 1)].frame_index) return;
  const std::int64_t number = offered_++;
  if (number % stride_ != 0) return;
  if (kept_ == static_cast<int>(slots_.size())) {
    // Keep the even positions (numbers that are multiples of 2 * stride), moving buffers, never copying.
    int w = 0;
    for (int r = 0; r < kept_; r += 2)
      std::swap(slots_[static_cast<std::size_t>(w++)], slots_[static_cast<std::size_t>(r)]);
    kept_ = w;
    stride_ *= 2;
    if (number % stride_ != 0) return;
  }
  KeyframeSaliencySample& slot = slots_[static_cast<std::size_t>(kept_++)];
  slot.frame_index = frame_index;
  image.copyTo(slot.image);
  map.copyTo(slot.map);
}

std::vector<KeyframeSaliencySample> KeyframeSaliencySamples::Picked() const {
  std::vector<KeyframeSaliencySample> picked;
  if (kept_ == 0) return picked;
  const int n = std::min(count_, kept_);
  for (int i = 0; i < n; ++i) {
    // Evenly from slot 0 to slot kept_ - 1; distinct because n <= kept_.
    const int slot =
        n == 1 ? 0 : static_cast<int>((static_cast<std::int64_t>(i) * (kept_ - 1) + (n - 1) / 2) / (n - 1));
    picked.push_back(slots_[static_cast<std::size_t>(slot)]);
  }
  return picked;
}

cv::Mat SaliencyOverlay(const cv::Mat& image, const cv::Mat& map, double alpha) {
  ATTSLAM_CHECK(image.type() == CV_8UC1 && map.type() == CV_8UC1 && image.size() == map.size());
  cv::Mat grey, colour, out;
  cv::cvtColor(image, grey, cv::COLOR_GRAY2BGR);
  cv::applyColorMap(map, colour, cv::COLORMAP_JET);
  cv::addWeighted(grey, 1.0 - alpha, colour, alpha, 0.0, out);
  return out;
}

}  // namespace attslam::saliency
