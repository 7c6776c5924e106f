#include "runtime/frontend/orb_adapter.h"

#include <string>

namespace attslam::frontend {

Result<kernels::orb::ImageView> OrbImageView(const cv::Mat& image) {
  if (image.empty()) return Status::InvalidArgument("ORB: the image is empty");
  if (image.dims != 2) {
    return Status::InvalidArgument("ORB: expected a 2-D image, found " + std::to_string(image.dims) + " dimensions");
  }
  if (image.type() != CV_8UC1) {
    return Status::InvalidArgument("ORB: expected an 8-bit single-channel image (CV_8UC1), found " +
                                   cv::typeToString(image.type()) + " (" + std::to_string(image.channels()) +
                                   " channel(s), " + std::to_string(8 * image.elemSize1()) + "-bit)");
  }
  return kernels::orb::ImageView{image.data, image.cols, image.rows, static_cast<std::ptrdiff_t>(image.step[0])};
}

Status ExtractOrb(kernels::orb::OrbExtractor& extractor, const cv::Mat& image, kernels::orb::OrbFeatures* out) {
  Result<kernels::orb::ImageView> view = OrbImageView(image);
  if (!view.ok()) {
    out->keypoints.clear();
    out->descriptors.clear();
    return view.status();
  }
  return extractor.Extract(*view, out);
}

void ToCvKeyPoints(const kernels::orb::OrbFeatures& features, std::vector<cv::KeyPoint>* keypoints) {
  keypoints->clear();
  keypoints->reserve(features.size());
  for (const kernels::orb::Keypoint& k : features.keypoints) {
    keypoints->emplace_back(cv::Point2f(k.x, k.y), k.size, k.angle, k.response, k.level, -1);
  }
}

cv::Mat DescriptorMat(const kernels::orb::OrbFeatures& features) {
  if (features.size() == 0) return cv::Mat(0, 32, CV_8UC1);
  return cv::Mat(static_cast<int>(features.size()), 32, CV_8UC1,
                 const_cast<std::uint8_t*>(features.descriptors.data()));
}

}  // namespace attslam::frontend
