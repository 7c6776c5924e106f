// Precomputed saliency maps in the Salient-EuRoC layout (Li et al. 2020's dataset): one 8-bit grey PNG per frame
// in one folder, named by the frame's timestamp in nanoseconds like the EuRoC images (DIR/1403715273262142976.png).
// `attslam saliency` writes such a folder; `attslam run --saliency maps:DIR` reads it back through this source.
//
// A map must exist for every frame asked for and match the frame's size: a missing file, one that does not decode
// (truncated, not a PNG), one that is not single-channel 8-bit, or one of another size is an error naming the
// frame's timestamp and the file. No resizing: a map of another size belongs to other images.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include "runtime/saliency/saliency_source.h"

namespace attslam::saliency {

class MapDirectorySaliency final : public SaliencySource {
 public:
  // NotFound when `dir` is not a folder.
  static Result<std::unique_ptr<MapDirectorySaliency>> Open(const std::filesystem::path& dir);

  // The map of the frame with timestamp `stamp_ns`; `frame` gives the size it must have.
  Status PredictAt(const cv::Mat& frame, std::int64_t stamp_ns, cv::Mat& map) override;
  // Without a timestamp there is no file to read: InvalidArgument.
  Status Predict(const cv::Mat& frame, cv::Mat& map) override;
  std::string name() const override { return "maps:" + dir_.string(); }

  // DIR/<stamp_ns>.png
  std::filesystem::path MapPath(std::int64_t stamp_ns) const;

 private:
  explicit MapDirectorySaliency(std::filesystem::path dir) : dir_(std::move(dir)) {}
  std::filesystem::path dir_;
};

}  // namespace attslam::saliency
