#include "runtime/saliency/center_bias.h"

#include <algorithm>
#include <cmath>

#include "kernels/common/status.h"

namespace attslam::saliency {

cv::Mat CenterBiasMap(cv::Size size, double sigma_fraction) {
  ATTSLAM_CHECK(size.width > 0 && size.height > 0);
  ATTSLAM_CHECK(sigma_fraction > 0);
  const double sigma = sigma_fraction * std::min(size.width, size.height);
  const double cx = (size.width - 1) / 2.0, cy = (size.height - 1) / 2.0;
  const double inv_two_sigma2 = 1.0 / (2 * sigma * sigma);
  cv::Mat map(size, CV_32F);
  for (int y = 0; y < size.height; ++y) {
    float* row = map.ptr<float>(y);
    const double dy2 = (y - cy) * (y - cy);
    for (int x = 0; x < size.width; ++x) {
      row[x] = static_cast<float>(std::exp(-((x - cx) * (x - cx) + dy2) * inv_two_sigma2));
    }
  }
  return map;
}

}  // namespace attslam::saliency
