#include "runtime/saliency/map_directory.h"

#include <string>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

namespace attslam::saliency {

Result<std::unique_ptr<MapDirectorySaliency>> MapDirectorySaliency::Open(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    return Status::NotFound("saliency maps: " + dir.string() + " is not a folder (expected one PNG per frame, " +
                            "named <timestamp_ns>.png, as `attslam saliency` writes)");
  }
  return std::unique_ptr<MapDirectorySaliency>(new MapDirectorySaliency(dir));
}

std::filesystem::path MapDirectorySaliency::MapPath(std::int64_t stamp_ns) const {
  return dir_ / (std::to_string(stamp_ns) + ".png");
}

Status MapDirectorySaliency::Predict(const cv::Mat&, cv::Mat&) {
  return Status::InvalidArgument("saliency maps of " + dir_.string() +
                                 " are looked up by frame timestamp: call PredictAt");
}

Status MapDirectorySaliency::PredictAt(const cv::Mat& frame, std::int64_t stamp_ns, cv::Mat& map) {
  const std::filesystem::path path = MapPath(stamp_ns);
  const std::string who = "saliency map of frame " + std::to_string(stamp_ns) + " (" + path.string() + ")";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return Status::NotFound(who + ": no such file");
  map = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (map.empty()) return Status::ParseError(who + ": cannot be decoded (truncated or not an image)");
  if (map.type() != CV_8UC1) {
    return Status::InvalidArgument(who + ": expected an 8-bit grey PNG, got " + std::to_string(map.channels()) +
                                   " channel(s) of depth " + std::to_string(map.depth()));
  }
  if (map.size() != frame.size()) {
    return Status::InvalidArgument(who + ": is " + std::to_string(map.cols) + "x" + std::to_string(map.rows) +
                                   ", expected the frame's " + std::to_string(frame.cols) + "x" +
                                   std::to_string(frame.rows));
  }
  return Status::Ok();
}

}  // namespace attslam::saliency
