// ORB-SLAM2 / ORB-SLAM3 settings files (OpenCV %YAML:1.0, read with cv::FileStorage):
//
//   Camera.type: "PinHole" | "KannalaBrandt8"     optional (ORB-SLAM3), PinHole by default
//   Camera.fx, fy, cx, cy                          required
//   Camera.k1, k2, p1, p2 [, k3]                   PinHole: required, k3 must be 0 or absent (the model here has
//                                                  k1 k2 p1 p2 only)
//   Camera.k1, k2, k3, k4                          KannalaBrandt8: required
//   Camera.width, Camera.height                    optional: ORB-SLAM2 takes the size from the images then, so
//                                                  the caller must pass the dataset's size
//   Camera.fps                                     optional (0 when absent; ORB-SLAM2 then assumes 30)
//   Camera.RGB                                     optional, 1 (RGB) by default; ignored for grey images
//   ORBextractor.nFeatures, scaleFactor, nLevels, iniThFAST, minThFAST   required, as in ORB-SLAM2
//   Entropy.mode: "off" | "veto" | "trigger" | "both"   optional (Attention-SLAM's entropy keyframes; core/options.h)
//   Entropy.threshold                              optional, a number > 0 (the paper's 0.9 by default)
//   Saliency.source: "none" | "salnavnet" | ...    optional, the text `attslam run --saliency` takes (checked when the
//                                                  run starts: runtime/saliency/source_spec.h)
//   Saliency.floor                                 optional, b in w = (p + b) / 255, a number in 0..255
//
// ORB-SLAM3's "File.version: "1.0"" layout names the intrinsics Camera1.fx ... Camera1.k1 ...; it is read too.
// Messages name the file and the field ("EuRoC.yaml: missing field Camera.fx (a number)").
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "kernels/common/status.h"
#include "runtime/core/calibration.h"
#include "runtime/core/options.h"
#include "runtime/io/image.h"

namespace attslam::io {

struct Settings {
  std::string path;                   // the file read, for messages
  CameraCalibration camera;           // validated; T_b_c is identity (settings files carry no extrinsics for monocular)
  OrbOptions orb;                     // validated
  EntropySettings entropy;            // what the file sets of Entropy.*, validated
  SaliencySettings saliency;          // what the file sets of Saliency.* (the floor validated)
  bool rgb = true;                    // Camera.RGB: colour order of colour input, 1 = RGB, 0 = BGR
  bool image_size_from_file = false;  // Camera.width/height were in the file (else from `dataset_size`)
};

// `dataset_size` is the size of the sequence's images: required when the file has no Camera.width/height, and
// checked against them when it has.
Result<Settings> ReadOrbSlamSettings(const std::filesystem::path& path,
                                     std::optional<ImageSize> dataset_size = std::nullopt);

}  // namespace attslam::io
