#include "runtime/saliency/saliency_source.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/saliency.hpp>

#include "kernels/cnn/model_file.h"
#include "runtime/saliency/center_bias.h"

namespace attslam::saliency {
namespace {

namespace cnn = kernels::cnn;

Status CheckFrame(const cv::Mat& frame, const std::string& who) {
  if (frame.empty()) return Status::InvalidArgument(who + ": empty frame");
  if (frame.type() != CV_8UC1 && frame.type() != CV_8UC3) {
    return Status::InvalidArgument(who + ": expected an 8-bit gray or BGR frame (CV_8UC1 or CV_8UC3), got type " +
                                   std::to_string(frame.type()) + " with " + std::to_string(frame.channels()) +
                                   " channels");
  }
  return Status::Ok();
}

// Min-max normalisation of a float map to 0..255 (all zeros when the map is constant), as f32_minmax_to_u8.
void MinMaxToU8(const cv::Mat& f32, cv::Mat& out) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(f32, &lo, &hi);
  if (hi > lo) {
    f32.convertTo(out, CV_8U, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  } else {
    out.create(f32.size(), CV_8UC1);
    out.setTo(0);
  }
}

}  // namespace

void AreaResizer::Axis::Build(int in, int out) {
  first.assign(1, 0), src.clear(), w.clear();
  const double scale = static_cast<double>(in) / out;
  for (int o = 0; o < out; ++o) {
    const double lo = o * scale, hi = (o + 1) * scale;
    for (int i = static_cast<int>(lo); i < in && i < hi; ++i) {
      const double overlap = std::min(hi, i + 1.0) - std::max(lo, static_cast<double>(i));
      if (overlap <= 1e-12) continue;
      src.push_back(i);
      w.push_back(static_cast<float>(overlap / scale));
    }
    first.push_back(static_cast<int>(src.size()));
  }
}

void AreaResizer::Resize(const cv::Mat& in, cv::Size size, cv::Mat& out) {
  ATTSLAM_CHECK((in.type() == CV_8UC1 || in.type() == CV_8UC3) && size.width > 0 && size.height > 0);
  if (in.cols != in_w_ || in.rows != in_h_ || size.width != out_w_ || size.height != out_h_) {
    in_w_ = in.cols, in_h_ = in.rows, out_w_ = size.width, out_h_ = size.height;
    x_.Build(in_w_, out_w_);
    y_.Build(in_h_, out_h_);
  }
  const int ch = in.channels();
  rows_.resize(static_cast<std::size_t>(in_h_) * out_w_ * ch);
  for (int y = 0; y < in_h_; ++y) {
    const std::uint8_t* row = in.ptr<std::uint8_t>(y);
    float* dst = rows_.data() + static_cast<std::size_t>(y) * out_w_ * ch;
    for (int o = 0; o < out_w_; ++o) {
      float acc[3] = {0, 0, 0};
      for (int t = x_.first[o]; t < x_.first[o + 1]; ++t) {
        const std::uint8_t* px = row + static_cast<std::size_t>(x_.src[t]) * ch;
        for (int c = 0; c < ch; ++c) acc[c] += x_.w[t] * px[c];
      }
      for (int c = 0; c < ch; ++c) dst[o * ch + c] = acc[c];
    }
  }
  out.create(size, in.type());
  const std::size_t row_len = static_cast<std::size_t>(out_w_) * ch;
  for (int o = 0; o < out_h_; ++o) {
    std::uint8_t* dst = out.ptr<std::uint8_t>(o);
    for (std::size_t i = 0; i < row_len; ++i) {
      float acc = 0;
      for (int t = y_.first[o]; t < y_.first[o + 1]; ++t) acc += y_.w[t] * rows_[y_.src[t] * row_len + i];
      dst[i] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(std::lround(acc)), 0, 255));
    }
  }
}

Result<std::unique_ptr<SalNavNetSaliency>> SalNavNetSaliency::Load(const std::string& path, kernels::Isa isa) {
  ATTSLAM_ASSIGN_OR_RETURN(cnn::SafetensorsFile file, cnn::ReadSafetensors(path));
  ATTSLAM_ASSIGN_OR_RETURN(cnn::ModelHeader header, cnn::ReadModelHeader(file, path));
  std::unique_ptr<SalNavNetSaliency> s(new SalNavNetSaliency());
  s->config_ = header.config;
  if (header.precision == "int8") {
    ATTSLAM_ASSIGN_OR_RETURN(cnn::ModelQ8 m, cnn::ModelQ8FromSafetensors(file, path));
    const cnn::QVariant v = cnn::BestQVariant(isa);
    s->q8_ = std::make_unique<cnn::NetworkQ8>(m.config, m.weights, v);
    s->name_ = "SalNavNet int8 (" + std::string(cnn::QVariantName(v)) + ")";
  } else {
    ATTSLAM_ASSIGN_OR_RETURN(cnn::ModelF32 m, cnn::ModelF32FromSafetensors(file, path));
    s->f32_ = std::make_unique<cnn::NetworkF32>(m.config, std::move(m.weights));
    s->name_ = "SalNavNet f32";
  }
  return s;
}

Status SalNavNetSaliency::Predict(const cv::Mat& frame, cv::Mat& map) {
  ATTSLAM_RETURN_IF_ERROR(CheckFrame(frame, name_));
  const cv::Mat* bgr = &frame;
  if (frame.channels() == 1) {
    // Gray -> BGR by replicating each pixel, in our own loop: cv::cvtColor would run it on OpenCV's thread pool,
    // which spreads the saliency stage onto the tracking core and allocates on the pool's own schedule.
    bgr_.create(frame.size(), CV_8UC3);
    for (int r = 0; r < frame.rows; ++r) {
      const std::uint8_t* g = frame.ptr<std::uint8_t>(r);
      std::uint8_t* out = bgr_.ptr<std::uint8_t>(r);
      for (int c = 0; c < frame.cols; ++c, out += 3) out[0] = out[1] = out[2] = g[c];
    }
    bgr = &bgr_;
  }
  // Area resampling to the network size, as SalEMA's pre-processing (cv2.INTER_AREA); the output is continuous.
  resizer_.Resize(*bgr, cv::Size(config_.width, config_.height), resized_);
  last_output_ = q8_ ? &q8_->Forward(resized_.data) : &f32_->Forward(resized_.data);
  cnn::f32_resize_bilinear(*last_output_, frame.rows, frame.cols, frame_map_);
  map.create(frame.size(), CV_8UC1);
  cnn::f32_minmax_to_u8(frame_map_, map.ptr<std::uint8_t>());
  return Status::Ok();
}

void SalNavNetSaliency::Reset() {
  if (q8_) q8_->Reset();
  if (f32_) f32_->Reset();
}

float SalNavNetSaliency::last_lambda() const {
  return q8_ ? q8_->last_lambda() : f32_->last_lambda();
}

Status CenterBiasSaliency::Predict(const cv::Mat& frame, cv::Mat& map) {
  ATTSLAM_RETURN_IF_ERROR(CheckFrame(frame, name()));
  if (cached_.size() != frame.size()) MinMaxToU8(CenterBiasMap(frame.size(), sigma_fraction_), cached_);
  cached_.copyTo(map);
  return Status::Ok();
}

struct SpectralResidualSaliency::Impl {
  cv::Ptr<cv::saliency::StaticSaliencySpectralResidual> sr = cv::saliency::StaticSaliencySpectralResidual::create();
  cv::Mat f32;
};

SpectralResidualSaliency::SpectralResidualSaliency() : impl_(std::make_unique<Impl>()) {}
SpectralResidualSaliency::~SpectralResidualSaliency() = default;

Status SpectralResidualSaliency::Predict(const cv::Mat& frame, cv::Mat& map) {
  ATTSLAM_RETURN_IF_ERROR(CheckFrame(frame, name()));
  // OpenCV's implementation works on a 64x64 gray copy and returns a CV_32F map at the frame size.
  if (!impl_->sr->computeSaliency(frame, impl_->f32)) {
    return Status::Internal(name() + ": OpenCV's computeSaliency failed");
  }
  MinMaxToU8(impl_->f32, map);
  return Status::Ok();
}

}  // namespace attslam::saliency
