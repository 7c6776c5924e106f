// libFuzzer harness of the trajectory readers: TUM (runtime/io/tum.h: ReadTumTrajectory), EuRoC's
// state_groundtruth_estimate0/data.csv (runtime/io/euroc.h: ReadEurocGroundTruth) and KITTI poses with and without
// a times file (runtime/io/kitti.h: ReadKittiPoses). The first byte picks the reader (its value mod 4, so the
// corpus files start with a readable '0'..'3'):
//   0 TUM   1 EuRoC ground truth   2 KITTI poses   3 KITTI poses '\0' KITTI times (split at the first NUL byte)
// and the rest is the file. A successful read promises a non-empty trajectory with strictly increasing stamps and
// finite poses with unit quaternions.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "runtime/io/euroc.h"
#include "runtime/io/kitti.h"
#include "runtime/io/tum.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

void Check(const attslam::Result<attslam::Trajectory>& r) {
  if (!r.ok()) return;
  ATTSLAM_FUZZ_CHECK(!r->empty(), "a successful read returned no poses");
  for (std::size_t i = 0; i < r->size(); ++i) {
    const attslam::StampedPose& p = r->poses[i];
    ATTSLAM_FUZZ_CHECK(i == 0 || p.t_ns > r->poses[i - 1].t_ns, "stamps not strictly increasing");
    ATTSLAM_FUZZ_CHECK(p.T_w_x.translation().allFinite(), "non-finite translation");
    ATTSLAM_FUZZ_CHECK(std::abs(p.T_w_x.unit_quaternion().norm() - 1.0) < 1e-9, "quaternion not normalised");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const attslam::fuzz::ScratchDir scratch("trajectory");
  const auto inside = scratch.Enter();
  if (size == 0) return 0;
  const std::string_view file = attslam::fuzz::AsText(data + 1, size - 1);
  switch (data[0] % 4) {
    case 0:
      Check(attslam::io::ReadTumTrajectory(scratch.Write("trajectory.txt", file)));
      break;
    case 1:
      Check(attslam::io::ReadEurocGroundTruth(scratch.Write("data.csv", file)));
      break;
    case 2: {
      const attslam::Result<attslam::Trajectory> r = attslam::io::ReadKittiPoses(scratch.Write("poses.txt", file));
      Check(r);
      // Without a times file pose i is at i seconds.
      if (r.ok()) {
        for (std::size_t i = 0; i < r->size(); ++i) {
          ATTSLAM_FUZZ_CHECK(r->poses[i].t_ns == static_cast<attslam::TimestampNs>(i) * attslam::io::kKittiIndexStepNs,
                             "pose " + std::to_string(i) + " not at i seconds");
        }
      }
      break;
    }
    default: {
      const std::size_t nul = file.find('\0');
      const std::string_view poses = file.substr(0, nul);
      const std::string_view times = nul == std::string_view::npos ? std::string_view() : file.substr(nul + 1);
      Check(attslam::io::ReadKittiPoses(scratch.Write("poses.txt", poses), scratch.Write("times.txt", times)));
      break;
    }
  }
  return 0;
}
