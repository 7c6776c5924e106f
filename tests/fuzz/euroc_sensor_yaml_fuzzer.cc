// libFuzzer harness of EuRoC's cam0/sensor.yaml reader (runtime/io/euroc.h: ReadEurocCameraYaml, yaml-cpp).
// A successful read promises a validated calibration, and FormatEurocCameraYaml promises a lossless round trip:
// writing the calibration back and reading it again gives the same numbers (T_BS within 1e-12: the reader takes
// the nearest rotation of the printed matrix, which may move the last bits).
#include <cstddef>
#include <cstdint>

#include "runtime/io/euroc.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const attslam::fuzz::ScratchDir scratch("euroc_sensor_yaml");
  const auto inside = scratch.Enter();
  const auto path = scratch.Write("sensor.yaml", attslam::fuzz::AsText(data, size));
  const attslam::Result<attslam::CameraCalibration> cam = attslam::io::ReadEurocCameraYaml(path);
  if (!cam.ok()) return 0;
  ATTSLAM_FUZZ_CHECK(cam->Validate().ok(), cam->Validate().message());

  const auto again_path = scratch.Write("again.yaml", attslam::io::FormatEurocCameraYaml(*cam));
  const attslam::Result<attslam::CameraCalibration> again = attslam::io::ReadEurocCameraYaml(again_path);
  ATTSLAM_FUZZ_CHECK(again.ok(), again.status().message());
  ATTSLAM_FUZZ_CHECK(again->model == cam->model && again->width == cam->width && again->height == cam->height,
                     "model or resolution changed in the round trip");
  ATTSLAM_FUZZ_CHECK(again->fx == cam->fx && again->fy == cam->fy && again->cx == cam->cx && again->cy == cam->cy,
                     "intrinsics changed in the round trip");
  ATTSLAM_FUZZ_CHECK(again->distortion == cam->distortion && again->rate_hz == cam->rate_hz,
                     "distortion or rate changed in the round trip");
  const double t_error = (again->T_b_c.matrix() - cam->T_b_c.matrix()).cwiseAbs().maxCoeff();
  ATTSLAM_FUZZ_CHECK(t_error <= 1e-12, "T_BS moved by " + std::to_string(t_error) + " in the round trip");
  return 0;
}
