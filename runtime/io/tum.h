// TUM formats (Sturm et al., IROS 2012):
//   trajectory files   "t tx ty tz qx qy qz qw" per line, t in seconds, '#' comments, separated by whitespace
//                      and/or commas; T_w_x of some frame x (the file does not say which).
//   RGB-D folders      rgb.txt ("timestamp filename", '#' comments) and optionally groundtruth.txt, whose poses
//                      are of the colour camera's optical centre (frame "camera").
//
// Stamps are parsed from their decimal text straight into integer nanoseconds (ParseSecondsToNs) and written
// back with nine decimals, so a write/read round trip keeps every nanosecond.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/core/trajectory.h"
#include "runtime/io/image.h"

namespace attslam::io {

// What a trajectory reader does with the order of the stamps (ReadTumTrajectory, ReadEurocGroundTruth):
//   kStrict     stamps must increase strictly, row after row (an error names the file:line otherwise); the
//               default, for sequences and run outputs, whose users rely on Trajectory's sorted invariant.
//   kAsWritten  the rows in file order, stamps repeated or decreasing as written: for `attslam eval`, which
//               pairs them as evo does (eval/association.h) and must read what other SLAM systems write
//               (ORB-SLAM repeats stamps after a reset).
enum class StampOrder { kStrict, kAsWritten };

// Rejects an empty file, a row without 8 fields, non-finite values, non-increasing stamps (kStrict only) and
// quaternions whose norm is not 1 within 1e-2 (they are normalised). Each message names file:line.
Result<Trajectory> ReadTumTrajectory(const std::filesystem::path& path, std::string frame = "unknown",
                                     StampOrder order = StampOrder::kStrict);

// One pose per line with a "# timestamp tx ty tz qx qy qz qw" header: stamps with nine decimals, numbers in
// their shortest exact form (round-trip exact). Atomic (temporary file + rename). An empty trajectory gives a
// file with only the header, which ReadTumTrajectory rejects as empty.
Status WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory);
std::string FormatTumTrajectory(const Trajectory& trajectory);

struct TumRgbdSequence {
  std::filesystem::path root;
  std::vector<ImageFrame> frames;          // from rgb.txt, every image exists
  std::optional<Trajectory> ground_truth;  // groundtruth.txt when present, frame "camera"
};

// rgb.txt: "timestamp filename" rows, stamps strictly increasing, filenames relative to `base_dir`.
Result<std::vector<ImageFrame>> ReadTumImageList(const std::filesystem::path& list_path,
                                                 const std::filesystem::path& base_dir,
                                                 MissingImages missing = MissingImages::kError);
Result<TumRgbdSequence> ReadTumRgbd(const std::filesystem::path& root, MissingImages missing = MissingImages::kError);

}  // namespace attslam::io
