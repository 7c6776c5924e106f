// KITTI odometry pose files (Geiger et al., CVPR 2012): one pose per line, the 12 numbers of the row-major 3x4
// matrix [R | t] = T_w_c (camera to world), separated by whitespace. Stamps come from an optional times file
// (one time in seconds per line, e.g. KITTI's times.txt); without one, pose i gets t = i seconds
// (t_ns = i * 1e9), so stamps stay integral, strictly increasing and pair the files by line index.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "kernels/common/status.h"
#include "runtime/core/trajectory.h"

namespace attslam::io {

inline constexpr TimestampNs kKittiIndexStepNs = 1'000'000'000;  // t_ns of pose i without a times file: i s

// Rejects an empty file, rows without 12 numbers, non-finite values and rotation blocks that are not rotations
// (|R^T R - I| > 1e-3 or det <= 0; the nearest rotation is kept). The times file, when given, must have exactly
// one strictly increasing time per pose. Trajectory::frame is "camera".
Result<Trajectory> ReadKittiPoses(const std::filesystem::path& poses_path,
                                  const std::optional<std::filesystem::path>& times_path = std::nullopt);

// Writes the poses (shortest exact numbers) and, when `times_path` is given, the stamps in seconds with nine
// decimals. Both atomic.
Status WriteKittiPoses(const std::filesystem::path& poses_path, const Trajectory& trajectory,
                       const std::optional<std::filesystem::path>& times_path = std::nullopt);

}  // namespace attslam::io
