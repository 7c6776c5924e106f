// EuRoC / ASL dataset folders (Burri et al., IJRR 2016), monocular: cam0 and the ground truth.
//
//   <root>/mav0/cam0/data.csv                        "#timestamp [ns],filename", then "ns,name.png" rows
//   <root>/mav0/cam0/data/<name>.png                 8-bit grey frames
//   <root>/mav0/cam0/sensor.yaml                     calibration in EuRoC's plain YAML (yaml-cpp)
//   <root>/mav0/state_groundtruth_estimate0/data.csv optional: ns, p_RS_R xyz, q_RS wxyz, v, b_w, b_a (17 cols)
//
// Conventions: T_BS in sensor.yaml maps sensor (camera) to body coordinates, so CameraCalibration::T_b_c =
// T_BS. The ground truth is the body (IMU) frame in the world: T_w_b, Trajectory::frame = "body". Camera poses
// are T_w_c = T_w_b * T_b_c.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "runtime/core/calibration.h"
#include "runtime/core/trajectory.h"
#include "runtime/io/image.h"
#include "runtime/io/tum.h"  // StampOrder

namespace attslam::io {

struct EurocSequence {
  std::filesystem::path mav0;              // the mav0 folder
  std::vector<ImageFrame> frames;          // strictly increasing stamps, every image exists
  CameraCalibration camera;                // from cam0/sensor.yaml, validated
  std::optional<Trajectory> ground_truth;  // T_w_b, when state_groundtruth_estimate0/data.csv exists

  // Frame i as 8-bit grey, its container verified and its size checked against the calibration.
  Result<cv::Mat> LoadImage(std::size_t i) const;
};

// `root` is the folder that contains mav0/, or mav0 itself.
Result<EurocSequence> ReadEuroc(const std::filesystem::path& root, MissingImages missing = MissingImages::kError);

// The mav0 folder of `root` (root/mav0, or root itself when it holds cam0/ or state_groundtruth_estimate0/);
// NotFound otherwise.
Result<std::filesystem::path> FindEurocMav0(const std::filesystem::path& root);

// cam0/data.csv: rows "ns,filename" with strictly increasing stamps; each image must exist in `data_dir`.
Result<std::vector<ImageFrame>> ReadEurocImageList(const std::filesystem::path& csv_path,
                                                   const std::filesystem::path& data_dir,
                                                   MissingImages missing = MissingImages::kError);
// sensor.yaml (camera_model pinhole; distortion_model radial-tangential/radtan or equidistant/equi).
Result<CameraCalibration> ReadEurocCameraYaml(const std::filesystem::path& yaml_path);
// state_groundtruth_estimate0/data.csv: 17 columns (or 8: ns, p, q, as in EuRoC-style estimate files
// "#timestamp [ns], p_RS_R_x [m], ..., q_RS_w [], ..."), finite rows, stamps strictly increasing (kStrict) or
// as written (kAsWritten, see tum.h); the quaternion is normalised (it must have norm 1 within 1e-2).
Result<Trajectory> ReadEurocGroundTruth(const std::filesystem::path& csv_path, StampOrder order = StampOrder::kStrict);

// sensor.yaml text for `camera` in EuRoC's layout, every number with full precision (lossless round trip).
std::string FormatEurocCameraYaml(const CameraCalibration& camera, std::string_view comment = "cam0");

}  // namespace attslam::io
