#include "runtime/io/kitti.h"

#include <cmath>
#include <vector>

#include "runtime/io/text_file.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;

// KITTI files print 7 significant digits: orthonormality errors up to ~1e-6 are normal.
constexpr double kRotationTolerance = 1e-3;

std::string Field(std::string_view s) {
  return "'" + std::string(s) + "'";
}

Result<std::vector<TimestampNs>> ReadTimes(const fs::path& path) {
  ATTSLAM_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(path));
  std::vector<TimestampNs> times;
  long previous_line = 0;
  for (const TextLine& line : file.lines()) {
    if (IsBlankOrComment(line.text)) continue;
    const std::vector<std::string_view> f = SplitFields(StripComment(line.text));
    if (f.size() != 1) {
      return file.ErrorAt(line.number, "expected one time in seconds, found " + std::to_string(f.size()) + " fields");
    }
    const std::optional<TimestampNs> t = ParseSecondsToNs(f[0]);
    if (!t) return file.ErrorAt(line.number, "expected a time in seconds, found " + Field(f[0]));
    if (!times.empty() && *t <= times.back()) {
      return file.ErrorAt(line.number, "times must increase: " + FormatNsAsSeconds(*t) + " s is not after " +
                                           FormatNsAsSeconds(times.back()) + " s (line " +
                                           std::to_string(previous_line) + ")");
    }
    times.push_back(*t);
    previous_line = line.number;
  }
  return times;
}

}  // namespace

Result<Trajectory> ReadKittiPoses(const fs::path& poses_path, const std::optional<fs::path>& times_path) {
  ATTSLAM_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(poses_path));
  Trajectory traj;
  traj.frame = "camera";
  traj.source = file.path();
  std::vector<long> lines;
  for (const TextLine& line : file.lines()) {
    if (IsBlankOrComment(line.text)) continue;
    const std::vector<std::string_view> f = SplitFields(StripComment(line.text));
    if (f.size() != 12) {
      return file.ErrorAt(line.number, "expected 12 numbers (row-major 3x4 [R|t]), found " + std::to_string(f.size()));
    }
    Matrix34d m;
    for (std::size_t i = 0; i < 12; ++i) {
      const std::optional<double> x = ParseDouble(f[i]);
      if (!x || !std::isfinite(*x)) {
        return file.ErrorAt(line.number,
                            "number " + std::to_string(i + 1) + ": expected a finite number, found " + Field(f[i]));
      }
      m(static_cast<int>(i / 4), static_cast<int>(i % 4)) = *x;
    }
    const Eigen::Matrix3d R = m.leftCols<3>();
    const double ortho_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (ortho_error > kRotationTolerance || R.determinant() <= 0) {
      return file.ErrorAt(line.number, "the 3x3 block is not a rotation (|R^T R - I| = " + FormatDouble(ortho_error) +
                                           ", det " + FormatDouble(R.determinant()) + ")");
    }
    const TimestampNs t = static_cast<TimestampNs>(traj.poses.size()) * kKittiIndexStepNs;
    traj.poses.push_back({t, SE3d::FromMatrix3x4(m)});
    lines.push_back(line.number);
  }
  if (traj.poses.empty()) return file.Error("no poses (empty trajectory)");
  if (times_path) {
    ATTSLAM_ASSIGN_OR_RETURN(std::vector<TimestampNs> times, ReadTimes(*times_path));
    if (times.size() != traj.poses.size()) {
      return Status::ParseErrorAt(times_path->string(), 0,
                                  "has " + std::to_string(times.size()) + " times for " +
                                      std::to_string(traj.poses.size()) + " poses in " + file.path() +
                                      " (expected one time per pose)");
    }
    for (std::size_t i = 0; i < times.size(); ++i) traj.poses[i].t_ns = times[i];
  }
  return traj;
}

Status WriteKittiPoses(const fs::path& poses_path, const Trajectory& trajectory,
                       const std::optional<fs::path>& times_path) {
  std::string poses;
  std::string times;
  for (std::size_t i = 0; i < trajectory.poses.size(); ++i) {
    const StampedPose& p = trajectory.poses[i];
    if (i > 0 && p.t_ns <= trajectory.poses[i - 1].t_ns) {
      return Status::InvalidArgument(poses_path.string() + ": refusing to write non-increasing stamps (pose " +
                                     std::to_string(i) + ")");
    }
    const Matrix34d m = p.T_w_x.matrix3x4();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) poses += FormatDouble(m(r, c)) + (r == 2 && c == 3 ? "\n" : " ");
    }
    times += FormatNsAsSeconds(p.t_ns) + "\n";
  }
  ATTSLAM_RETURN_IF_ERROR(WriteFileAtomic(poses_path, poses));
  if (times_path) ATTSLAM_RETURN_IF_ERROR(WriteFileAtomic(*times_path, times));
  return Status::Ok();
}

}  // namespace attslam::io
