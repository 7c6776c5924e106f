// Saliency sources: what turns a camera frame into the 0..255 attention map whose value p at a keypoint becomes its
// bundle-adjustment weight w = (p + b) / 255.
//
//   SalNavNetSaliency         the SalNavNet model of a model file (f32 reference or int8, kernels/cnn), run as a clip:
//                             consecutive calls share the frame-correlation lambda and the adaptive EMA state
//   CenterBiasSaliency        a centred Gaussian (center_bias.h), the classic baseline
//   SpectralResidualSaliency  OpenCV contrib's spectral residual (Hou and Zhang, CVPR 2007), a classical baseline
//
// Every source takes an 8-bit frame of any size, gray (CV_8UC1) or BGR (CV_8UC3), and writes a CV_8UC1 map of the
// same size, min-max normalised to 0..255 as the paper's maps are. Buffers are kept between calls: once warmed up
// at a fixed frame size SalNavNet allocates nothing per frame.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/cnn/salnavnet.h"
#include "kernels/cnn/salnavnet_q8.h"
#include "kernels/common/isa.h"
#include "kernels/common/status.h"

namespace attslam::saliency {

class SaliencySource {
 public:
  virtual ~SaliencySource() = default;
  // frame: CV_8UC1 or CV_8UC3 (BGR), non-empty; map: CV_8UC1 of frame's size. InvalidArgument otherwise.
  virtual Status Predict(const cv::Mat& frame, cv::Mat& map) = 0;
  // The map of the frame taken at stamp_ns. A source computed from the pixels ignores the stamp; one that reads
  // precomputed maps (map_directory.h) needs it.
  virtual Status PredictAt(const cv::Mat& frame, std::int64_t stamp_ns, cv::Mat& map) {
    (void)stamp_ns;
    return Predict(frame, map);
  }
  // Starts a new clip (SalNavNet forgets the previous frame and the EMA state).
  virtual void Reset() {}
  virtual std::string name() const = 0;
};

// Area (box) resampling of an 8-bit image with interleaved channels, tables built once per size pair: output pixel
// o averages the source pixels under [o s, (o + 1) s), s = in / out, each weighted by its overlap (the same rule as
// cv::INTER_AREA and PIL's BOX, and what SalEMA and our training resize with). cv::resize builds its area tables on
// every call; this allocates only when the sizes change.
class AreaResizer {
 public:
  // in: CV_8UC1 or CV_8UC3; out is (re)created at `size` with in's type.
  void Resize(const cv::Mat& in, cv::Size size, cv::Mat& out);

 private:
  struct Axis {
    std::vector<int> first;  // per output: index of its first tap; taps of o are [first[o], first[o + 1])
    std::vector<int> src;    // per tap: source index
    std::vector<float> w;    // per tap: weight (the taps of one output sum to 1)
    void Build(int in, int out);
  };
  int in_w_ = 0, in_h_ = 0, out_w_ = 0, out_h_ = 0;
  Axis x_, y_;
  std::vector<float> rows_;  // in_h x out_w x channels: the horizontal pass
};

class SalNavNetSaliency final : public SaliencySource {
 public:
  // Loads an f32 or int8 model file (the precision is read from its metadata). `isa` picks the int8 kernels
  // (the best variant of that level the CPU has). Errors name the file and the tensor or field.
  static Result<std::unique_ptr<SalNavNetSaliency>> Load(const std::string& path,
                                                         kernels::Isa isa = kernels::BestIsa());
  Status Predict(const cv::Mat& frame, cv::Mat& map) override;
  void Reset() override;
  std::string name() const override { return name_; }

  const kernels::cnn::NetworkConfig& config() const { return config_; }
  bool is_int8() const { return q8_ != nullptr; }
  float last_lambda() const;
  // The sigmoid map at network size of the last Predict (values in (0, 1)), before resizing and normalising.
  const kernels::cnn::TensorF32& network_output() const { return *last_output_; }

 private:
  SalNavNetSaliency() = default;
  kernels::cnn::NetworkConfig config_;
  std::unique_ptr<kernels::cnn::NetworkF32> f32_;
  std::unique_ptr<kernels::cnn::NetworkQ8> q8_;
  std::string name_;
  AreaResizer resizer_;
  cv::Mat bgr_, resized_;              // frame as BGR; at network size
  kernels::cnn::TensorF32 frame_map_;  // sigmoid map at frame size
  const kernels::cnn::TensorF32* last_output_ = nullptr;
};

class CenterBiasSaliency final : public SaliencySource {
 public:
  explicit CenterBiasSaliency(double sigma_fraction = 0.25) : sigma_fraction_(sigma_fraction) {}
  Status Predict(const cv::Mat& frame, cv::Mat& map) override;
  std::string name() const override { return "centre bias"; }

 private:
  double sigma_fraction_;
  cv::Mat cached_;  // the map of the last frame size
};

class SpectralResidualSaliency final : public SaliencySource {
 public:
  SpectralResidualSaliency();
  ~SpectralResidualSaliency() override;
  Status Predict(const cv::Mat& frame, cv::Mat& map) override;
  std::string name() const override { return "spectral residual"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace attslam::saliency
