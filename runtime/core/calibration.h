// Camera calibration as read from a dataset (EuRoC sensor.yaml, ORB-SLAM settings, TUM-VI) and handed to the
// camera models (camera.h). Plain data; Validate() names the bad field.
#pragma once

#include <array>
#include <string>

#include "kernels/common/status.h"
#include "runtime/core/lie.h"

namespace attslam {

enum class CameraModelType {
  kPinholeRadtan,  // pinhole + radial-tangential (k1, k2, p1, p2), EuRoC cam0/cam1
  kEquidistant,    // pinhole + Kannala-Brandt equidistant fisheye (k1..k4), TUM-VI
};

std::string_view CameraModelName(CameraModelType model);

struct CameraCalibration {
  CameraModelType model = CameraModelType::kPinholeRadtan;
  int width = 0;   // pixels
  int height = 0;  // pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // radtan: k1, k2, p1, p2;  equidistant: k1, k2, k3, k4
  std::array<double, 4> distortion{0, 0, 0, 0};
  double rate_hz = 0;  // frame rate; 0 when the source does not say
  SE3d T_b_c;          // camera to body (EuRoC's T_BS); identity when the source has none

  // Positive sizes and focal lengths, principal point inside the image, finite distortion and rate >= 0.
  // The message names the field, e.g. "camera.fx: must be > 0, got -1".
  Status Validate() const;
};

// EuRoC MAV cam0 (VI-Sensor MT9M034, ../shared/data/euroc_gt/cam0_sensor.yaml): 752x480 at 20 Hz,
// radial-tangential, and its real T_BS. The default camera of `attslam synth` and of the tests.
CameraCalibration EurocCam0Calibration();

}  // namespace attslam
