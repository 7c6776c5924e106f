// Writes a monocular EuRoC/ASL sequence (what ReadEuroc reads): cam0 frames, data.csv, sensor.yaml and the
// body-frame ground truth. Used by the synthetic-sequence renderer.
//
// Everything goes into a hidden temporary sibling folder of the destination; Commit() writes the index files and
// renames the folder into place in one step (after flushing the file system, so that a crash cannot leave a
// complete-looking folder of empty files); an error never leaves a sequence that looks complete. A writer
// destroyed without Commit() removes its temporary folder. Callers may add their own files to staging() before
// Commit(); they move with the sequence.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/status.h"
#include "runtime/core/calibration.h"
#include "runtime/core/trajectory.h"

namespace attslam::io {

struct EurocWriterOptions {
  bool overwrite = false;        // replace an existing destination folder on Commit()
  std::string comment = "cam0";  // sensor.yaml "comment:"
};

class EurocWriter {
 public:
  // Writes the image file at the given path (named "<t_ns>.png", in cam0/data/); any format LoadGrayImage reads.
  using ImageWriteFn = std::function<Status(const std::filesystem::path& path)>;

  // `root` is the sequence folder to create; it will contain mav0/. Fails when the camera does not validate,
  // or when `root` exists and options.overwrite is false.
  static Result<EurocWriter> Create(const std::filesystem::path& root, const CameraCalibration& camera,
                                    EurocWriterOptions options = {});

  EurocWriter(EurocWriter&& other) noexcept;
  EurocWriter& operator=(EurocWriter&& other) noexcept;
  EurocWriter(const EurocWriter&) = delete;
  EurocWriter& operator=(const EurocWriter&) = delete;
  ~EurocWriter();

  // Stamps must strictly increase. The image must be 8-bit grey of the calibration's size.
  Status AddFrame(TimestampNs t_ns, const cv::Mat& image);
  Status AddFrame(TimestampNs t_ns, const ImageWriteFn& write_image);
  // Body-frame ground truth T_w_b; stamps must strictly increase. Velocity and bias columns are written as 0.
  Status AddGroundTruth(const StampedPose& T_w_b);
  Status AddGroundTruth(const Trajectory& T_w_b);

  // Writes data.csv, sensor.yaml and the ground-truth csv (when any pose was added) and renames the sequence
  // into place. Requires at least one frame. The writer is finished afterwards, whatever the outcome.
  Status Commit();

  const std::filesystem::path& root() const { return root_; }
  const std::filesystem::path& staging() const { return staging_; }  // the temporary folder, until Commit()
  std::size_t frame_count() const { return frames_.size(); }

 private:
  EurocWriter() = default;
  void Discard();
  Status CheckOpen() const;

  std::filesystem::path root_;
  std::filesystem::path staging_;
  CameraCalibration camera_;
  EurocWriterOptions options_;
  std::vector<TimestampNs> frames_;
  std::vector<StampedPose> ground_truth_;
  bool finished_ = false;
};

}  // namespace attslam::io
