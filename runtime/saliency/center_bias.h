// The centre-bias map: human fixations cluster near the image centre, so a centred Gaussian is the classic
// baseline every saliency model is compared against (Judd et al., ICCV 2009), and a saliency source of its own
// (CenterBiasSaliency in saliency_source.h).
#pragma once

#include <opencv2/core.hpp>

namespace attslam::saliency {

// exp(-r^2 / (2 sigma^2)), r the distance to the image centre ((w - 1) / 2, (h - 1) / 2), one isotropic
// sigma = sigma_fraction * min(width, height) px. CV_32F, peak 1 at the centre.
// Needs a positive size and sigma_fraction (checked).
cv::Mat CenterBiasMap(cv::Size size, double sigma_fraction = 0.25);

}  // namespace attslam::saliency
