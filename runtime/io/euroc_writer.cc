#include "runtime/io/euroc_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "runtime/io/euroc.h"
#include "runtime/io/text_file.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kGroundTruthHeader =
    "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z [],"
    "v_RS_R_x [m s^-1],v_RS_R_y [m s^-1],v_RS_R_z [m s^-1],b_w_RS_S_x [rad s^-1],b_w_RS_S_y [rad s^-1],"
    "b_w_RS_S_z [rad s^-1],b_a_RS_S_x [m s^-2],b_a_RS_S_y [m s^-2],b_a_RS_S_z [m s^-2]\n";

fs::path Cam0(const fs::path& root) {
  return root / "mav0" / "cam0";
}
std::string ImageName(TimestampNs t) {
  return std::to_string(t) + ".png";
}

// Inside the staging folder files need no rename of their own (the folder is renamed whole) nor an fsync each:
// Commit() flushes the file system once, before the rename, so a crash never leaves a complete-looking
// sequence with empty files.
Status WriteBytes(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return Status::IoError(path.string() + ": write failed");
  return Status::Ok();
}

Status EncodePng(const fs::path& path, const cv::Mat& image) {
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", image, png)) return Status::IoError(path.string() + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return Status::IoError(path.string() + ": PNG encoding failed: " + e.what());
  }
  return WriteBytes(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

Status SyncFileSystem(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(dir.string() + ": cannot open to flush: " + std::strerror(errno));
  const bool ok = ::syncfs(fd) == 0;
  const std::string err = ok ? "" : std::strerror(errno);
  ::close(fd);
  if (!ok) return Status::IoError(dir.string() + ": flushing to disk failed: " + err);
  return Status::Ok();
}

}  // namespace

Result<EurocWriter> EurocWriter::Create(const fs::path& root, const CameraCalibration& camera,
                                        EurocWriterOptions options) {
  const Status valid = camera.Validate();
  if (!valid.ok()) return valid.WithContext("EuRoC writer");
  std::error_code ec;
  if (root.empty()) return Status::InvalidArgument("EuRoC writer: empty destination path");
  if (fs::exists(root, ec) && !options.overwrite) {
    return Status::InvalidArgument(root.string() + ": destination exists (set overwrite to replace it)");
  }
  EurocWriter w;
  w.root_ = root;
  w.camera_ = camera;
  w.options_ = std::move(options);
  w.staging_ = UniqueSiblingPath(root);
  if (!fs::create_directories(Cam0(w.staging_) / "data", ec) || ec) {
    return Status::IoError(w.staging_.string() + ": cannot create the temporary sequence folder: " + ec.message());
  }
  return w;
}

EurocWriter::EurocWriter(EurocWriter&& other) noexcept {
  *this = std::move(other);
}

EurocWriter& EurocWriter::operator=(EurocWriter&& other) noexcept {
  if (this != &other) {
    Discard();
    root_ = std::move(other.root_);
    staging_ = std::move(other.staging_);
    camera_ = other.camera_;
    options_ = std::move(other.options_);
    frames_ = std::move(other.frames_);
    ground_truth_ = std::move(other.ground_truth_);
    finished_ = other.finished_;
    other.staging_.clear();
    other.finished_ = true;
  }
  return *this;
}

EurocWriter::~EurocWriter() {
  Discard();
}

void EurocWriter::Discard() {
  if (!finished_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
  finished_ = true;
}

Status EurocWriter::CheckOpen() const {
  if (finished_ || staging_.empty()) {
    return Status::InvalidArgument(root_.string() + ": EuRoC writer already committed or discarded");
  }
  return Status::Ok();
}

Status EurocWriter::AddFrame(TimestampNs t_ns, const cv::Mat& image) {
  ATTSLAM_RETURN_IF_ERROR(CheckOpen());
  if (image.type() != CV_8UC1) {
    return Status::InvalidArgument(root_.string() + ": frame " + std::to_string(t_ns) +
                                   ": expected an 8-bit single-channel image");
  }
  if (image.cols != camera_.width || image.rows != camera_.height) {
    return Status::InvalidArgument(root_.string() + ": frame " + std::to_string(t_ns) + " is " +
                                   std::to_string(image.cols) + "x" + std::to_string(image.rows) + ", expected " +
                                   std::to_string(camera_.width) + "x" + std::to_string(camera_.height) +
                                   " (the calibration's resolution)");
  }
  return AddFrame(t_ns, [&image](const fs::path& path) { return EncodePng(path, image); });
}

Status EurocWriter::AddFrame(TimestampNs t_ns, const ImageWriteFn& write_image) {
  ATTSLAM_RETURN_IF_ERROR(CheckOpen());
  if (!frames_.empty() && t_ns <= frames_.back()) {
    return Status::InvalidArgument(root_.string() + ": frame stamps must increase: " + std::to_string(t_ns) +
                                   " is not after " + std::to_string(frames_.back()));
  }
  const fs::path path = Cam0(staging_) / "data" / ImageName(t_ns);
  ATTSLAM_RETURN_IF_ERROR(write_image(path));
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return Status::IoError(path.string() + ": the image callback returned ok but wrote no file");
  }
  frames_.push_back(t_ns);
  return Status::Ok();
}

Status EurocWriter::AddGroundTruth(const StampedPose& T_w_b) {
  ATTSLAM_RETURN_IF_ERROR(CheckOpen());
  if (!ground_truth_.empty() && T_w_b.t_ns <= ground_truth_.back().t_ns) {
    return Status::InvalidArgument(root_.string() +
                                   ": ground-truth stamps must increase: " + std::to_string(T_w_b.t_ns) +
                                   " is not after " + std::to_string(ground_truth_.back().t_ns));
  }
  if (!T_w_b.T_w_x.translation().allFinite() || !T_w_b.T_w_x.unit_quaternion().coeffs().allFinite()) {
    return Status::InvalidArgument(root_.string() + ": ground-truth pose at " + std::to_string(T_w_b.t_ns) +
                                   " is not finite");
  }
  ground_truth_.push_back(T_w_b);
  return Status::Ok();
}

Status EurocWriter::AddGroundTruth(const Trajectory& T_w_b) {
  if (T_w_b.frame != "body" && T_w_b.frame != "unknown") {
    return Status::InvalidArgument(root_.string() + ": EuRoC ground truth is of the body frame, got a trajectory of " +
                                   "the '" + T_w_b.frame + "' frame");
  }
  for (const StampedPose& p : T_w_b.poses) ATTSLAM_RETURN_IF_ERROR(AddGroundTruth(p));
  return Status::Ok();
}

Status EurocWriter::Commit() {
  ATTSLAM_RETURN_IF_ERROR(CheckOpen());
  // Whatever happens below, this writer is done; on failure the destructor-equivalent cleanup runs here.
  struct Cleanup {
    EurocWriter* w;
    bool keep = false;
    ~Cleanup() {
      if (!keep) w->Discard();
    }
  } cleanup{this};

  if (frames_.empty()) return Status::InvalidArgument(root_.string() + ": no frames were added to the sequence");
  const fs::path cam0 = Cam0(staging_);
  std::string csv = "#timestamp [ns],filename\n";
  for (TimestampNs t : frames_) csv += std::to_string(t) + "," + ImageName(t) + "\n";
  ATTSLAM_RETURN_IF_ERROR(WriteBytes(cam0 / "data.csv", csv));
  ATTSLAM_RETURN_IF_ERROR(WriteBytes(cam0 / "sensor.yaml", FormatEurocCameraYaml(camera_, options_.comment)));

  if (!ground_truth_.empty()) {
    const fs::path gt_dir = staging_ / "mav0" / "state_groundtruth_estimate0";
    std::error_code ec;
    fs::create_directories(gt_dir, ec);
    if (ec) return Status::IoError(gt_dir.string() + ": cannot create: " + ec.message());
    std::string gt(kGroundTruthHeader);
    for (const StampedPose& p : ground_truth_) {
      const Eigen::Vector3d& t = p.T_w_x.translation();
      const Eigen::Quaterniond& q = p.T_w_x.unit_quaternion();
      gt += std::to_string(p.t_ns);
      for (double v : {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()}) gt += "," + FormatDouble(v);
      gt += ",0,0,0,0,0,0,0,0,0\n";
    }
    ATTSLAM_RETURN_IF_ERROR(WriteBytes(gt_dir / "data.csv", gt));
  }
  ATTSLAM_RETURN_IF_ERROR(SyncFileSystem(staging_));

  std::error_code ec;
  if (fs::exists(root_, ec)) {
    if (!options_.overwrite) return Status::InvalidArgument(root_.string() + ": destination appeared meanwhile");
    fs::remove_all(root_, ec);
    if (ec) return Status::IoError(root_.string() + ": cannot remove the old sequence: " + ec.message());
  }
  fs::rename(staging_, root_, ec);
  if (ec) return Status::IoError(root_.string() + ": cannot move the sequence into place: " + ec.message());
  cleanup.keep = true;
  finished_ = true;
  staging_.clear();
  return Status::Ok();
}

}  // namespace attslam::io
