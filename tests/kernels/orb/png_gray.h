// Reading the real EuRoC frames in kernel tests without OpenCV or zlib (see png_gray.cc).
#pragma once

#include <string>

#include "tests/kernels/orb/orb_test_images.h"

namespace attslam::kernels::orb::testing {

// Decodes an 8-bit greyscale, non-interlaced PNG into *image (stride = width). False with *error on failure.
bool ReadGrayPng(const std::string& path, TestImage* image, std::string* error);

}  // namespace attslam::kernels::orb::testing
