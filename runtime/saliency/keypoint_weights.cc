#include "runtime/saliency/keypoint_weights.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace attslam::saliency {

Status WeightOptions::Validate() const {
  if (!(floor >= 0 && floor <= 255)) {
    return Status::InvalidArgument("Saliency.floor: expected b in [0, 255] (w = (p + b) / 255), got " +
                                   std::to_string(floor));
  }
  return Status::Ok();
}

Status KeypointWeights(const cv::Mat& map, std::span<const kernels::orb::Keypoint> keypoints,
                       const WeightOptions& options, std::vector<float>* weights) {
  ATTSLAM_CHECK(weights != nullptr);
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  if (map.empty() || map.type() != CV_8UC1) {
    return Status::InvalidArgument("saliency map: expected a non-empty 8-bit single-channel (CV_8UC1) image");
  }
  weights->resize(keypoints.size());
  const int max_x = map.cols - 1, max_y = map.rows - 1;
  const double inv_255 = 1.0 / 255.0;
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    // lround of a finite float; keypoints come from the extractor, inside the image.
    const int x = std::clamp(static_cast<int>(std::lround(keypoints[i].x)), 0, max_x);
    const int y = std::clamp(static_cast<int>(std::lround(keypoints[i].y)), 0, max_y);
    (*weights)[i] = static_cast<float>((map.at<std::uint8_t>(y, x) + options.floor) * inv_255);
  }
  return Status::Ok();
}

}  // namespace attslam::saliency
