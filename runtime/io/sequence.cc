#include "runtime/io/sequence.h"

#include "runtime/io/euroc.h"
#include "runtime/io/settings.h"
#include "runtime/io/tum.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;

}  // namespace

std::string_view DatasetLayoutName(DatasetLayout layout) {
  switch (layout) {
    case DatasetLayout::kEuroc:
      return "euroc";
    case DatasetLayout::kTumRgbd:
      return "tum-rgbd";
  }
  return "unknown";
}

Result<DatasetLayout> DetectLayout(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::NotFound(path.string() + ": sequence folder not found");
  if (!fs::is_directory(path, ec))
    return Status::InvalidArgument(path.string() + ": expected a sequence folder, found a file");
  if (fs::is_directory(path / "mav0" / "cam0", ec) || fs::is_directory(path / "cam0", ec)) return DatasetLayout::kEuroc;
  if (fs::is_regular_file(path / "rgb.txt", ec)) return DatasetLayout::kTumRgbd;
  if (fs::is_directory(path / "mav0", ec)) {
    return Status::NotFound(path.string() + ": EuRoC folder without mav0/cam0/ (no images)");
  }
  return Status::NotFound(path.string() +
                          ": no images found: expected a EuRoC/ASL sequence (mav0/cam0/data.csv) "
                          "or a TUM RGB-D folder (rgb.txt)");
}

Result<Sequence> OpenSequence(const fs::path& path, const OpenSequenceOptions& options) {
  ATTSLAM_ASSIGN_OR_RETURN(const DatasetLayout layout, DetectLayout(path));
  Sequence seq;
  seq.layout = layout;
  seq.root = path;

  if (layout == DatasetLayout::kEuroc) {
    ATTSLAM_ASSIGN_OR_RETURN(EurocSequence euroc, ReadEuroc(path, options.missing_images));
    seq.frames = std::move(euroc.frames);
    seq.camera = euroc.camera;
    seq.ground_truth = std::move(euroc.ground_truth);
    seq.calibration_source = (euroc.mav0 / "cam0" / "sensor.yaml").string();
    if (options.settings) {
      ATTSLAM_ASSIGN_OR_RETURN(Settings settings,
                               ReadOrbSlamSettings(*options.settings, ImageSize{seq.camera.width, seq.camera.height}));
      const SE3d T_b_c = seq.camera.T_b_c;
      seq.camera = settings.camera;
      seq.camera.T_b_c = T_b_c;
      if (seq.camera.rate_hz == 0) seq.camera.rate_hz = euroc.camera.rate_hz;
      seq.orb = settings.orb;
      seq.entropy = settings.entropy;
      seq.saliency = settings.saliency;
      seq.calibration_source = settings.path;
    }
    return seq;
  }

  ATTSLAM_ASSIGN_OR_RETURN(TumRgbdSequence tum, ReadTumRgbd(path, options.missing_images));
  if (!options.settings) {
    return Status::NotFound(path.string() +
                            ": a TUM RGB-D folder has no camera calibration: pass a settings file "
                            "(ORB-SLAM2 format, e.g. TUM1.yaml)");
  }
  seq.frames = std::move(tum.frames);
  seq.ground_truth = std::move(tum.ground_truth);
  ATTSLAM_ASSIGN_OR_RETURN(const ImageSize size, ReadImageSize(seq.frames.front().path));
  ATTSLAM_ASSIGN_OR_RETURN(Settings settings, ReadOrbSlamSettings(*options.settings, size));
  seq.camera = settings.camera;
  seq.orb = settings.orb;
  seq.entropy = settings.entropy;
  seq.saliency = settings.saliency;
  seq.calibration_source = settings.path;
  return seq;
}

Result<cv::Mat> Sequence::LoadImage(std::size_t i) const {
  ATTSLAM_CHECK(i < frames.size());
  return LoadGrayImage(frames[i].path, {camera.width, camera.height}, "the image size in " + calibration_source);
}

std::vector<TimestampNs> Sequence::stamps() const {
  std::vector<TimestampNs> out;
  out.reserve(frames.size());
  for (const ImageFrame& f : frames) out.push_back(f.t_ns);
  return out;
}

}  // namespace attslam::io
