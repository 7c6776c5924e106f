#include "runtime/io/tum.h"

#include <cmath>

#include "runtime/io/text_file.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;

constexpr double kQuaternionNormTolerance = 1e-2;  // see euroc.cc

std::string Field(std::string_view s) {
  return "'" + std::string(s) + "'";
}

Status NotIncreasing(const TextFile& file, long line, TimestampNs t, TimestampNs previous, long previous_line) {
  return file.ErrorAt(line, "timestamps must increase: " + FormatNsAsSeconds(t) + " s is not after " +
                                FormatNsAsSeconds(previous) + " s (line " + std::to_string(previous_line) + ")");
}

}  // namespace

Result<Trajectory> ReadTumTrajectory(const fs::path& path, std::string frame, StampOrder order) {
  ATTSLAM_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(path));
  Trajectory traj;
  traj.frame = std::move(frame);
  traj.source = file.path();
  long previous_line = 0;
  for (const TextLine& line : file.lines()) {
    if (IsBlankOrComment(line.text)) continue;
    const std::vector<std::string_view> f = SplitFields(StripComment(line.text));
    if (f.size() != 8) {
      return file.ErrorAt(line.number,
                          "expected 8 fields 'timestamp tx ty tz qx qy qz qw', found " + std::to_string(f.size()));
    }
    const std::optional<TimestampNs> t = ParseSecondsToNs(f[0]);
    if (!t) return file.ErrorAt(line.number, "expected a timestamp in seconds, found " + Field(f[0]));
    double v[7];
    for (std::size_t i = 0; i < 7; ++i) {
      const std::optional<double> x = ParseDouble(f[i + 1]);
      if (!x || !std::isfinite(*x)) {
        return file.ErrorAt(line.number,
                            "field " + std::to_string(i + 2) + ": expected a finite number, found " + Field(f[i + 1]));
      }
      v[i] = *x;
    }
    if (order == StampOrder::kStrict && !traj.poses.empty() && *t <= traj.poses.back().t_ns) {
      return NotIncreasing(file, line.number, *t, traj.poses.back().t_ns, previous_line);
    }
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // file order qx qy qz qw
    if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
      return file.ErrorAt(
          line.number, "expected a unit quaternion qx qy qz qw in fields 5-8, its norm is " + FormatDouble(q.norm()));
    }
    traj.poses.push_back({*t, SE3d(q, Eigen::Vector3d(v[0], v[1], v[2]))});
    previous_line = line.number;
  }
  if (traj.poses.empty()) return file.Error("no poses (empty trajectory)");
  return traj;
}

std::string FormatTumTrajectory(const Trajectory& trajectory) {
  std::string out = "# timestamp tx ty tz qx qy qz qw";
  if (trajectory.frame != "unknown" && !trajectory.frame.empty()) out += "  (T_w_" + trajectory.frame + ")";
  out += "\n";
  for (const StampedPose& p : trajectory.poses) {
    const Eigen::Vector3d& t = p.T_w_x.translation();
    const Eigen::Quaterniond& q = p.T_w_x.unit_quaternion();
    out += FormatNsAsSeconds(p.t_ns);
    for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) out += " " + FormatDouble(v);
    out += "\n";
  }
  return out;
}

Status WriteTumTrajectory(const fs::path& path, const Trajectory& trajectory) {
  for (std::size_t i = 1; i < trajectory.poses.size(); ++i) {
    if (trajectory.poses[i].t_ns <= trajectory.poses[i - 1].t_ns) {
      return Status::InvalidArgument(path.string() + ": refusing to write non-increasing stamps (pose " +
                                     std::to_string(i) + ")");
    }
  }
  return WriteFileAtomic(path, FormatTumTrajectory(trajectory));
}

Result<std::vector<ImageFrame>> ReadTumImageList(const fs::path& list_path, const fs::path& base_dir,
                                                 MissingImages missing) {
  ATTSLAM_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(list_path));
  std::vector<ImageFrame> frames;
  long previous_line = 0;
  for (const TextLine& line : file.lines()) {
    if (IsBlankOrComment(line.text)) continue;
    const std::vector<std::string_view> f = SplitFields(StripComment(line.text));
    if (f.size() != 2) {
      return file.ErrorAt(line.number, "expected 2 fields 'timestamp filename', found " + std::to_string(f.size()));
    }
    const std::optional<TimestampNs> t = ParseSecondsToNs(f[0]);
    if (!t) return file.ErrorAt(line.number, "expected a timestamp in seconds, found " + Field(f[0]));
    if (!frames.empty() && *t <= frames.back().t_ns) {
      return NotIncreasing(file, line.number, *t, frames.back().t_ns, previous_line);
    }
    fs::path image = base_dir / fs::path(std::string(f[1]));
    std::error_code ec;
    if (missing == MissingImages::kError && !fs::is_regular_file(image, ec)) {
      return Status(StatusCode::kNotFound, file.path() + ":" + std::to_string(line.number) + ": image " + Field(f[1]) +
                                               " is listed but not found at " + image.string());
    }
    frames.push_back({*t, std::move(image)});
    previous_line = line.number;
  }
  return frames;
}

Result<TumRgbdSequence> ReadTumRgbd(const fs::path& root, MissingImages missing) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return Status::NotFound(root.string() + ": TUM RGB-D folder not found");
  TumRgbdSequence seq;
  seq.root = root;
  ATTSLAM_ASSIGN_OR_RETURN(seq.frames, ReadTumImageList(root / "rgb.txt", root, missing));
  if (seq.frames.empty()) {
    return Status::ParseErrorAt((root / "rgb.txt").string(), 0,
                                "lists no images (a sequence needs at least one frame)");
  }
  const fs::path gt = root / "groundtruth.txt";
  if (fs::exists(gt, ec)) {
    ATTSLAM_ASSIGN_OR_RETURN(Trajectory traj, ReadTumTrajectory(gt, "camera"));
    seq.ground_truth = std::move(traj);
  }
  return seq;
}

}  // namespace attslam::io
