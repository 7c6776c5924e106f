// One front for every dataset layout: OpenSequence(path) finds out what the folder is and returns its frames,
// calibration and ground truth.
//
//   EuRoC/ASL    <path>/mav0/cam0/ or <path>/cam0/ (path = mav0): calibration from cam0/sensor.yaml; ground truth
//                T_w_b (frame "body") from state_groundtruth_estimate0/data.csv when present.
//   TUM RGB-D    <path>/rgb.txt: no calibration in the folder, so a settings file (ORB-SLAM2 TUM1.yaml ...) is
//                required; ground truth T_w_c (frame "camera") from groundtruth.txt when present.
//
// When a settings file is given it provides the intrinsics and the ORB options for either layout; for EuRoC the
// camera-to-body extrinsics still come from sensor.yaml, and the image sizes must agree.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "runtime/core/calibration.h"
#include "runtime/core/options.h"
#include "runtime/core/trajectory.h"
#include "runtime/io/image.h"

namespace attslam::io {

enum class DatasetLayout { kEuroc, kTumRgbd };
std::string_view DatasetLayoutName(DatasetLayout layout);  // "euroc", "tum-rgbd"

struct Sequence {
  DatasetLayout layout = DatasetLayout::kEuroc;
  std::filesystem::path root;      // the folder opened
  std::vector<ImageFrame> frames;  // at least one, strictly increasing stamps, every image exists
  CameraCalibration camera;        // validated
  std::optional<OrbOptions> orb;   // from the settings file, when one was given
  EntropySettings entropy;         // Entropy.* of the settings file (empty without one)
  SaliencySettings saliency;       // Saliency.* of the settings file (empty without one)
  std::optional<Trajectory> ground_truth;
  std::string calibration_source;  // the file the intrinsics came from, for messages

  // Frame i as 8-bit grey, container verified, size checked against the calibration.
  Result<cv::Mat> LoadImage(std::size_t i) const;
  std::vector<TimestampNs> stamps() const;
};

struct OpenSequenceOptions {
  std::optional<std::filesystem::path> settings;  // ORB-SLAM2 settings file; required for TUM RGB-D
  MissingImages missing_images = MissingImages::kError;
};

// NotFound for a path that is neither layout, ParseError / NotFound naming file:line for bad content, and
// "lists no images" for a sequence without frames.
Result<Sequence> OpenSequence(const std::filesystem::path& path, const OpenSequenceOptions& options = {});

// The layout of `path`, or NotFound saying what was looked for.
Result<DatasetLayout> DetectLayout(const std::filesystem::path& path);

}  // namespace attslam::io
