// OpenCV at the edge of the ORB kernels: cv::Mat in, kernel image views out, and the kernel's keypoints and
// descriptors as cv::KeyPoint / cv::Mat where OpenCV code (matchers, drawing) wants them.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "kernels/orb/orb_extractor.h"

namespace attslam::frontend {

// A view of `image` for the kernels: it must be 8-bit single-channel (CV_8UC1), 2-D and non-empty; otherwise an
// InvalidArgument that says what was found ("expected an 8-bit single-channel image (CV_8UC1), found CV_8UC3").
Result<kernels::orb::ImageView> OrbImageView(const cv::Mat& image);

// Checks `image` as above and extracts into *out.
Status ExtractOrb(kernels::orb::OrbExtractor& extractor, const cv::Mat& image, kernels::orb::OrbFeatures* out);

// Keypoints as OpenCV's: pt, size, angle (degrees), response, octave = level, class_id -1.
void ToCvKeyPoints(const kernels::orb::OrbFeatures& features, std::vector<cv::KeyPoint>* keypoints);
// An N x 32 CV_8UC1 header over features.descriptors (no copy; valid while `features` is unchanged).
cv::Mat DescriptorMat(const kernels::orb::OrbFeatures& features);

}  // namespace attslam::frontend
