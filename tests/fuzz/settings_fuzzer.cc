// libFuzzer harness of the ORB-SLAM settings reader (runtime/io/settings.h: ReadOrbSlamSettings, which parses with
// cv::FileStorage). Each input is one settings file, read twice: without a dataset size (Camera.width/height must
// be in the file) and with EuRoC's 752x480 (taken when the file has none, checked against it when it has).
// A successful read promises a validated camera and ORB options.
#include <cstddef>
#include <cstdint>
#include <optional>

#include "runtime/io/settings.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

void Check(const attslam::Result<attslam::io::Settings>& r) {
  if (!r.ok()) return;
  ATTSLAM_FUZZ_CHECK(r->camera.Validate().ok(), r->camera.Validate().message());
  ATTSLAM_FUZZ_CHECK(r->orb.Validate().ok(), r->orb.Validate().message());
  ATTSLAM_FUZZ_CHECK(!r->saliency.floor || (*r->saliency.floor >= 0.0 && *r->saliency.floor <= 255.0),
                     "Saliency.floor outside 0..255");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const attslam::fuzz::ScratchDir scratch("settings");
  const auto inside = scratch.Enter();
  const auto path = scratch.Write("settings.yaml", attslam::fuzz::AsText(data, size));
  Check(attslam::io::ReadOrbSlamSettings(path));
  Check(attslam::io::ReadOrbSlamSettings(path, attslam::io::ImageSize{752, 480}));
  return 0;
}
