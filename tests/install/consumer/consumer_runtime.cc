// Links every layer through attslam::runtime: builds the SLAM system on the EuRoC camera and tracks one blank
// frame (too few features to initialise, so the frame is simply not tracked).
#include <cstdio>

#include <opencv2/core.hpp>

#include "runtime/core/calibration.h"
#include "runtime/core/camera.h"
#include "runtime/slam/system.h"

int main() {
  auto camera_or = attslam::Camera::Create(attslam::EurocCam0Calibration());
  if (!camera_or.ok()) return 1;
  const attslam::Camera& camera = *camera_or;
  auto system = attslam::slam::System::Create(attslam::slam::SystemOptions(), camera);
  if (!system.ok()) {
    std::fprintf(stderr, "System::Create: %s\n", system.status().message().c_str());
    return 1;
  }
  const cv::Mat frame(camera.height(), camera.width(), CV_8UC1, cv::Scalar(128));
  auto result = (*system)->ProcessFrame(frame, 0, 0);
  if (!result.ok() || result->tracked) return 1;
  (*system)->Finish();
  std::printf("consumer_runtime: ok\n");
  return 0;
}
