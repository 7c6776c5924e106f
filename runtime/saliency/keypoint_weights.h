// Attention-SLAM's per-keypoint weights (Li et al. 2020, eq. 3): w_i = (p_i + b) / 255, p_i the saliency map's
// value (0..255) at keypoint i and b a constant floor, so that a keypoint in a region of saliency 0 keeps weight
// b / 255 and a frame with a small salient area still tracks. The weight multiplies the robust reprojection cost of
// that keypoint's observations in every optimisation: pose-only in tracking, the initial two-view BA, local BA.
//
// The map is of the raw (distorted) image, so p_i is read at the keypoint's raw position, the pixel that contains
// it (pixel centres at integer coordinates, as OpenCV and kernels/orb place them): round to nearest, clamped to
// the image so that a keypoint on the last half pixel reads the border pixel.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "kernels/orb/orb_extractor.h"

namespace attslam::saliency {

struct WeightOptions {
  // b in w = (p + b) / 255. 0 would let a zero-saliency keypoint vanish from the cost; 255 halves the contrast
  // between the most and least salient keypoints, w in [1, 2].
  double floor = 64.0;
  Status Validate() const;
};

// weights[i] = (map(round(y_i), round(x_i)) + floor) / 255 for each keypoint; map must be CV_8UC1, non-empty.
// InvalidArgument (naming what) for another type or an empty map. `weights` is resized to keypoints.size() and
// reuses its storage, so a warm caller allocates nothing.
Status KeypointWeights(const cv::Mat& map, std::span<const kernels::orb::Keypoint> keypoints,
                       const WeightOptions& options, std::vector<float>* weights);

}  // namespace attslam::saliency
