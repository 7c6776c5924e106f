// Image frames of a sequence and loading them safely.
//
// cv::imread on a truncated PNG may print a libpng warning and still return an image whose lower part is
// garbage, and on a truncated JPEG it pads with grey. A SLAM run on such a frame fails far from the cause, so
// images are read as bytes and their container is checked before decoding: PNG chunk structure (signature,
// IHDR first, every chunk complete with a matching CRC-32, IEND present and last), JPEG start/end markers.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "runtime/core/trajectory.h"

namespace attslam::io {

struct ImageFrame {
  TimestampNs t_ns = 0;
  std::filesystem::path path;  // absolute or relative to the working directory, ready to open
};

// What an image list (EuRoC cam0/data.csv, TUM rgb.txt) does with a listed image that is not there:
// kError (default) refuses the list, naming the line and the file; kKeep keeps the frame, whose image then fails
// to load when its turn comes (for a run that skips bad frames, `attslam run --skip-bad-frames`).
enum class MissingImages { kError, kKeep };

struct ImageSize {
  int width = 0;
  int height = 0;
  bool operator==(const ImageSize&) const = default;
};

// Checks the PNG container in `bytes` (read from `path`, named in messages): signature, IHDR as the first
// chunk, every chunk within the file and its CRC-32 correct, an IEND chunk and nothing but it at the end.
Status VerifyPng(const std::vector<std::uint8_t>& bytes, const std::string& path);
// Checks that `bytes` start with the JPEG SOI marker and end with EOI (trailing padding bytes allowed).
Status VerifyJpeg(const std::vector<std::uint8_t>& bytes, const std::string& path);

// Reads `path` as an 8-bit single-channel image (colour is converted to grey, 16-bit scaled to 8-bit), after
// verifying the container as above. When `expected` is non-zero the decoded size must equal it; the message
// then names the file, the expected and the actual size, and `size_source` (e.g. "sensor.yaml resolution").
Result<cv::Mat> LoadGrayImage(const std::filesystem::path& path, ImageSize expected = {},
                              std::string_view size_source = "the calibration");

// The size of an image without decoding its pixels where the format allows (PNG IHDR); else decodes it.
Result<ImageSize> ReadImageSize(const std::filesystem::path& path);

// Writes an 8-bit (1 or 3 channel) or 16-bit image as PNG, atomically (temporary file + rename).
Status WritePng(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace attslam::io
