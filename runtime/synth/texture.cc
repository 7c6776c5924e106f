#include "runtime/synth/texture.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "runtime/io/image.h"

namespace attslam::synth {
namespace {

bool IsPowerOfTwo(int x) { return x > 0 && (x & (x - 1)) == 0; }

// Wrap-around addressing; n is a power of two, so the mask also maps negative i correctly (two's complement).
inline int Wrap(int i, int n) { return i & (n - 1); }

}  // namespace

Result<MipTexture> MipTexture::FromImage(const cv::Mat& image) {
  if (image.empty() || image.type() != CV_8UC1) {
    return Status::InvalidArgument("texture: expected an 8-bit single-channel image");
  }
  if (!IsPowerOfTwo(image.cols) || !IsPowerOfTwo(image.rows) || image.cols < 4 || image.rows < 4) {
    return Status::InvalidArgument("texture: width and height must be powers of two >= 4, got " +
                                   std::to_string(image.cols) + "x" + std::to_string(image.rows));
  }
  MipTexture tex;
  cv::Mat level;
  image.convertTo(level, CV_32F);
  tex.levels_.push_back(level);
  while (level.cols > 1 && level.rows > 1) {
    cv::Mat next;
    cv::resize(level, next, cv::Size(level.cols / 2, level.rows / 2), 0, 0, cv::INTER_AREA);  // 2x2 box mean
    tex.levels_.push_back(next);
    level = next;
  }
  return tex;
}

float MipTexture::SampleLevel(int level, float u, float v) const {
  const cv::Mat& m = levels_[static_cast<std::size_t>(level)];
  const float scale = 1.0f / static_cast<float>(1 << level);
  // Texel centres sit at half-integers: shift so that bilinear weights are centred.
  const float x = u * scale - 0.5f;
  const float y = v * scale - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  const int x0 = Wrap(static_cast<int>(fx), m.cols), x1 = Wrap(static_cast<int>(fx) + 1, m.cols);
  const int y0 = Wrap(static_cast<int>(fy), m.rows), y1 = Wrap(static_cast<int>(fy) + 1, m.rows);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y1);
  const float top = r0[x0] + ax * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + ax * (r1[x1] - r1[x0]);
  return top + ay * (bottom - top);
}

float MipTexture::Sample(float u, float v, float lod) const {
  const float max_level = static_cast<float>(levels_.size() - 1);
  lod = std::clamp(lod, 0.0f, max_level);
  const int l0 = static_cast<int>(lod);
  const float a = lod - static_cast<float>(l0);
  const float s0 = SampleLevel(l0, u, v);
  if (a <= 1e-3f || l0 + 1 >= static_cast<int>(levels_.size())) return s0;
  return s0 + a * (SampleLevel(l0 + 1, u, v) - s0);
}

cv::Mat GenerateProceduralTexture(int size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  // Base: value noise over four octaves, so flat regions still have some structure.
  cv::Mat acc(size, size, CV_32F, cv::Scalar(0));
  float amplitude = 60.0f;
  for (int cells = 4; cells <= 32; cells *= 2) {
    cv::Mat coarse(cells, cells, CV_32F);
    for (int i = 0; i < cells * cells; ++i) coarse.at<float>(i) = (unit(rng) - 0.5f) * amplitude;
    cv::Mat up;
    cv::resize(coarse, up, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
    acc += up;
    amplitude *= 0.6f;
  }
  acc += 128.0f;
  // Shapes with sharp edges and corners from a quarter of the texture down to ~3 texels; more of the small ones,
  // so every mip level keeps corners. Drawn with wrap-around so the tiling has no seam.
  cv::Mat canvas;
  acc.convertTo(canvas, CV_8U);
  for (int scale = size / 4; scale >= 3; scale = scale * 2 / 3) {
    const int count = std::max(6, static_cast<int>(0.5 * size * size / (double(scale) * scale)));
    for (int k = 0; k < std::min(count, 4000); ++k) {
      const int x = static_cast<int>(unit(rng) * size), y = static_cast<int>(unit(rng) * size);
      const int w = std::max(2, static_cast<int>(scale * (0.4f + unit(rng))));
      const int h = std::max(2, static_cast<int>(scale * (0.4f + unit(rng))));
      const int grey = static_cast<int>(unit(rng) * 255.0f);
      const float kind = unit(rng);
      for (int dx : {0, -size}) {
        for (int dy : {0, -size}) {
          if (kind < 0.55f) {
            cv::rectangle(canvas, cv::Rect(x + dx, y + dy, w, h), cv::Scalar(grey), cv::FILLED);
          } else if (kind < 0.8f) {
            cv::circle(canvas, cv::Point(x + dx, y + dy), w / 2, cv::Scalar(grey), cv::FILLED, cv::LINE_AA);
          } else {
            cv::line(canvas, cv::Point(x + dx, y + dy), cv::Point(x + dx + w, y + dy + h), cv::Scalar(grey),
                     std::max(1, scale / 8), cv::LINE_AA);
          }
        }
      }
    }
  }
  return canvas;
}

cv::Mat GenerateRepeatedTexture(int size, RepeatedPattern pattern, int units, std::uint64_t seed) {
  // Unit size in texels: bricks and panels are twice as wide as high, tiles square; all divide the size, so the
  // texture still tiles without a seam.
  const int unit_w = size / units;
  const int unit_h = pattern == RepeatedPattern::kTiles ? unit_w : unit_w / 2;
  // The face of one unit: the procedural texture's corners and blobs at the unit's scale, its contrast lowered so
  // the joints stay the strongest edges, as on a wall.
  int face_size = 4;
  while (face_size < unit_w) face_size *= 2;
  cv::Mat face_full = GenerateProceduralTexture(face_size, seed * 2654435761u + 17);
  cv::Mat face;
  face_full(cv::Rect(0, 0, unit_w, unit_h)).convertTo(face, CV_32F, 0.6, 0.4 * 128.0);
  const int joint = std::max(2, unit_w / 24);
  const float joint_grey = pattern == RepeatedPattern::kTiles ? 215.0f : 45.0f;
  cv::Mat out(size, size, CV_32F);
  for (int y = 0; y < size; ++y) {
    const int row = y / unit_h;
    const int shift = pattern == RepeatedPattern::kBricks && row % 2 == 1 ? unit_w / 2 : 0;
    const int fy = y % unit_h;
    float* o = out.ptr<float>(y);
    for (int x = 0; x < size; ++x) {
      const int fx = (x + shift) % unit_w;
      const bool in_joint = fx < joint || fy < joint;
      o[x] = in_joint ? joint_grey : face.at<float>(fy, fx);
    }
  }
  if (pattern == RepeatedPattern::kPanels) {  // a rivet near each corner of every panel
    for (int y0 = 0; y0 < size; y0 += unit_h) {
      for (int x0 = 0; x0 < size; x0 += unit_w) {
        const int r = std::max(2, unit_w / 20), m = joint + 2 * r;
        for (const cv::Point c : {cv::Point(x0 + m, y0 + m), cv::Point(x0 + unit_w - m, y0 + m),
                                  cv::Point(x0 + m, y0 + unit_h - m), cv::Point(x0 + unit_w - m, y0 + unit_h - m)}) {
          cv::circle(out, c, r, cv::Scalar(235.0), cv::FILLED, cv::LINE_AA);
          cv::circle(out, c, r, cv::Scalar(30.0), 1, cv::LINE_AA);
        }
      }
    }
  }
  // The grain: value noise of +-4 grey levels at 8 and 32 cells across the texture (tileable: the cells divide
  // the size), not periodic with the units.
  std::mt19937_64 rng(seed ^ 0x9E3779B97F4A7C15ull);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  for (const int cells : {8, 32}) {
    cv::Mat coarse(cells, cells, CV_32F);
    for (int i = 0; i < cells * cells; ++i) coarse.at<float>(i) = 4.0f * unit(rng);
    cv::Mat up;
    cv::resize(coarse, up, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
    out += up;
  }
  cv::Mat canvas;
  out.convertTo(canvas, CV_8U);
  return canvas;
}

cv::Mat GenerateCheckerTexture(int squares, int square_px) {
  cv::Mat m(squares * square_px, squares * square_px, CV_8U);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) {
      m.at<std::uint8_t>(y, x) = ((x / square_px + y / square_px) % 2 == 0) ? 230 : 25;
    }
  }
  return m;
}

Result<std::vector<cv::Mat>> LoadPhotoTextures(const std::filesystem::path& dir, int size) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    return Status::NotFound(dir.string() + ": texture folder does not exist or is not a folder");
  }
  std::vector<std::filesystem::path> files;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) return Status::IoError(dir.string() + ": cannot read texture folder: " + ec.message());
  for (const auto& entry : it) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (entry.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg")) files.push_back(entry.path());
  }
  if (files.empty()) return Status::NotFound(dir.string() + ": no .png/.jpg/.jpeg image in the texture folder");
  std::sort(files.begin(), files.end());
  std::vector<cv::Mat> out;
  cv::Ptr<cv::CLAHE> clahe = cv::createCLAHE(8.0, cv::Size(16, 16));
  for (const auto& f : files) {
    ATTSLAM_ASSIGN_OR_RETURN(cv::Mat grey, io::LoadGrayImage(f));
    const int side = std::min(grey.cols, grey.rows);
    const cv::Mat square = grey(cv::Rect((grey.cols - side) / 2, (grey.rows - side) / 2, side, side));
    cv::Mat resized;
    cv::resize(square, resized, cv::Size(size, size), 0, 0, cv::INTER_AREA);
    // Local contrast (CLAHE): photographs of stone in daylight are flat in their shadows, and a surface without
    // corners in some region would leave that part of the image without keypoints, unlike a real lit room.
    clahe->apply(resized, resized);
    out.push_back(resized);
  }
  return out;
}

}  // namespace attslam::synth
