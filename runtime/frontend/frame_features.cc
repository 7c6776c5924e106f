#include "runtime/frontend/frame_features.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "runtime/frontend/orb_adapter.h"

namespace attslam::frontend {

ScalePyramid ScalePyramid::Make(int levels, double scale_factor) {
  ScalePyramid p;
  p.levels = levels;
  p.scale_factor = scale_factor;
  p.log_scale_factor = std::log(scale_factor);
  p.scale.resize(levels);
  p.sigma2.resize(levels);
  p.inv_sigma2.resize(levels);
  double s = 1.0;
  for (int l = 0; l < levels; ++l) {
    p.scale[l] = s;
    p.sigma2[l] = s * s;
    p.inv_sigma2[l] = 1.0 / (s * s);
    s *= scale_factor;
  }
  return p;
}

int ScalePyramid::PredictLevel(double distance, double max_distance) const {
  // Clamped as a double: the ratio is infinite for distance 0, and casting an out-of-range double is undefined.
  const double level = std::ceil(std::log(max_distance / distance) / log_scale_factor);
  if (!(level > 0)) return 0;  // also NaN
  return level >= levels - 1 ? levels - 1 : static_cast<int>(level);
}

bool FeatureGrid::CellOf(double x, double y, int* col, int* row) const {
  // Compared as doubles before the cast (NaN fails both comparisons).
  const double c = std::floor((x - bounds.min_x) * inv_cell_width);
  const double r = std::floor((y - bounds.min_y) * inv_cell_height);
  if (!(c >= 0 && c < kCols && r >= 0 && r < kRows)) return false;
  *col = static_cast<int>(c);
  *row = static_cast<int>(r);
  return true;
}

void FrameFeatures::FeaturesInArea(double x, double y, double radius, int min_level, int max_level,
                                   std::vector<int>* out) const {
  out->clear();
  if (grid.cell_start.empty() || !std::isfinite(x) || !std::isfinite(y) || !(radius >= 0)) return;
  // Cell ranges clamped as doubles, then cast (a far-away or huge query must not overflow the int cast).
  auto clamp_cell = [](double v, int n) { return static_cast<int>(std::clamp(v, -1.0, static_cast<double>(n))); };
  const int min_col = std::max(0, clamp_cell(std::floor((x - grid.bounds.min_x - radius) * grid.inv_cell_width),
                                             FeatureGrid::kCols));
  const int max_col = std::min(FeatureGrid::kCols - 1,
                               clamp_cell(std::ceil((x - grid.bounds.min_x + radius) * grid.inv_cell_width),
                                          FeatureGrid::kCols));
  const int min_row = std::max(0, clamp_cell(std::floor((y - grid.bounds.min_y - radius) * grid.inv_cell_height),
                                             FeatureGrid::kRows));
  const int max_row = std::min(FeatureGrid::kRows - 1,
                               clamp_cell(std::ceil((y - grid.bounds.min_y + radius) * grid.inv_cell_height),
                                          FeatureGrid::kRows));
  if (min_col > max_col || min_row > max_row) return;
  const bool check_levels = min_level > 0 || max_level >= 0;
  for (int r = min_row; r <= max_row; ++r) {
    for (int c = min_col; c <= max_col; ++c) {
      const int cell = r * FeatureGrid::kCols + c;
      for (std::uint32_t k = grid.cell_start[cell]; k < grid.cell_start[cell + 1]; ++k) {
        const int i = static_cast<int>(grid.cell_index[k]);
        if (check_levels) {
          const int level = keypoints[i].level;
          if (level < min_level || (max_level >= 0 && level > max_level)) continue;
        }
        const Eigen::Vector2d& u = undistorted[i];
        if (std::abs(u.x() - x) < radius && std::abs(u.y() - y) < radius) out->push_back(i);
      }
    }
  }
}

void BuildFeatureGrid(const ImageBounds& bounds, std::span<const Eigen::Vector2d> undistorted, FeatureGrid* grid,
                      std::vector<std::uint32_t>* scratch) {
  constexpr int kCells = FeatureGrid::kCols * FeatureGrid::kRows;
  constexpr std::uint32_t kOutside = kCells;
  grid->bounds = bounds;
  grid->inv_cell_width = FeatureGrid::kCols / (bounds.max_x - bounds.min_x);
  grid->inv_cell_height = FeatureGrid::kRows / (bounds.max_y - bounds.min_y);
  grid->cell_start.assign(kCells + 1, 0);
  scratch->resize(undistorted.size());
  // Counting sort by cell: counts, prefix sums, then placement (stable, so indices stay ascending per cell).
  for (std::size_t i = 0; i < undistorted.size(); ++i) {
    int c = 0, r = 0;
    const bool inside = grid->CellOf(undistorted[i].x(), undistorted[i].y(), &c, &r);
    (*scratch)[i] = inside ? static_cast<std::uint32_t>(r * FeatureGrid::kCols + c) : kOutside;
    if (inside) ++grid->cell_start[(*scratch)[i] + 1];
  }
  for (int c = 0; c < kCells; ++c) grid->cell_start[c + 1] += grid->cell_start[c];
  grid->cell_index.resize(grid->cell_start[kCells]);
  // Place with a moving cursor per cell; cell_start is restored afterwards by shifting.
  for (std::size_t i = 0; i < undistorted.size(); ++i) {
    const std::uint32_t cell = (*scratch)[i];
    if (cell == kOutside) continue;
    grid->cell_index[grid->cell_start[cell]++] = static_cast<std::uint32_t>(i);
  }
  for (int c = kCells; c > 0; --c) grid->cell_start[c] = grid->cell_start[c - 1];
  grid->cell_start[0] = 0;
}

Result<std::unique_ptr<FeatureExtractor>> FeatureExtractor::Create(const OrbOptions& orb, const Camera& camera) {
  ATTSLAM_RETURN_IF_ERROR(orb.Validate());
  kernels::orb::OrbExtractorOptions options;
  options.features = orb.features;
  options.scale_factor = static_cast<float>(orb.scale_factor);
  options.levels = orb.levels;
  options.ini_fast = orb.ini_fast;
  options.min_fast = orb.min_fast;
  ATTSLAM_ASSIGN_OR_RETURN(const kernels::Isa isa, kernels::IsaFromEnvironment());
  ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<kernels::orb::OrbExtractor> extractor,
                           kernels::orb::OrbExtractor::Create(options, isa));
  ATTSLAM_ASSIGN_OR_RETURN(ImageBounds bounds, camera.UndistortedImageBounds());
  return std::unique_ptr<FeatureExtractor>(new FeatureExtractor(
      std::move(extractor), camera, bounds, ScalePyramid::Make(orb.levels, orb.scale_factor)));
}

FeatureExtractor::FeatureExtractor(std::unique_ptr<kernels::orb::OrbExtractor> orb, const Camera& camera,
                                   ImageBounds bounds, ScalePyramid pyramid)
    : orb_(std::move(orb)), camera_(camera), bounds_(bounds), pyramid_(std::move(pyramid)) {}

kernels::Isa FeatureExtractor::isa() const { return orb_->isa(); }

Status FeatureExtractor::Extract(const cv::Mat& image, FrameFeatures* out) {
  if (image.cols != camera_.width() || image.rows != camera_.height()) {
    return Status::InvalidArgument("image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                   " but the calibration says " + std::to_string(camera_.width()) + "x" +
                                   std::to_string(camera_.height()));
  }
  ATTSLAM_RETURN_IF_ERROR(ExtractOrb(*orb_, image, &orb_features_));
  const std::size_t n = orb_features_.size();
  out->keypoints.assign(orb_features_.keypoints.begin(), orb_features_.keypoints.end());
  out->descriptors.assign(orb_features_.descriptors.begin(), orb_features_.descriptors.end());
  out->undistorted.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const kernels::orb::Keypoint& k = orb_features_.keypoints[i];
    // A keypoint whose undistortion fails keeps its distorted position (Camera::UndistortPoint); such points lie
    // at the very rim of a wide lens, where being a pixel off matters less than dropping the feature.
    camera_.UndistortPoint(Eigen::Vector2d(k.x, k.y), &out->undistorted[i]);
  }
  BuildFeatureGrid(bounds_, out->undistorted, &out->grid, &cell_of_);
  return Status::Ok();
}

}  // namespace attslam::frontend
