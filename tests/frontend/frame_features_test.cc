// ScalePyramid (Make, PredictLevel and its clamping), BuildFeatureGrid (compressed rows, bounds, reuse) and
// FrameFeatures::FeaturesInArea against a brute-force search, at the grid borders, with points outside the
// bounds and with level filters.
#include "runtime/frontend/frame_features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace attslam::frontend {
namespace {

// ---------------------------------------------------------------------------------------------------------------
// ScalePyramid

TEST(ScalePyramid, MakeFillsPowersOfTheScaleFactor) {
  const ScalePyramid p = ScalePyramid::Make(8, 1.2);
  EXPECT_EQ(p.levels, 8);
  EXPECT_EQ(p.scale_factor, 1.2);
  EXPECT_NEAR(p.log_scale_factor, std::log(1.2), 1e-15);
  ASSERT_EQ(p.scale.size(), 8u);
  ASSERT_EQ(p.sigma2.size(), 8u);
  ASSERT_EQ(p.inv_sigma2.size(), 8u);
  for (int l = 0; l < 8; ++l) {
    EXPECT_NEAR(p.scale[l], std::pow(1.2, l), 1e-12) << l;
    EXPECT_NEAR(p.sigma2[l], std::pow(1.2, 2 * l), 1e-12) << l;
    EXPECT_NEAR(p.inv_sigma2[l] * p.sigma2[l], 1.0, 1e-15) << l;
  }
  EXPECT_EQ(p.scale[0], 1.0);
  const ScalePyramid one = ScalePyramid::Make(1, 2.0);
  ASSERT_EQ(one.scale.size(), 1u);
  EXPECT_EQ(one.scale[0], 1.0);
  EXPECT_EQ(one.inv_sigma2[0], 1.0);
}

TEST(ScalePyramid, PredictLevelIsTheCeilOfTheLogRatio) {
  const ScalePyramid p = ScalePyramid::Make(8, 1.2);
  EXPECT_EQ(p.PredictLevel(2.0, 2.0), 0);                        // at max_distance: level 0
  EXPECT_EQ(p.PredictLevel(2.0, 2.0 * std::pow(1.2, 2.5)), 3);   // between levels 2 and 3: ceil
  EXPECT_EQ(p.PredictLevel(2.0, 2.0 * std::pow(1.2, 0.01)), 1);  // just closer than max: already level 1
  EXPECT_EQ(p.PredictLevel(2.0, 2.0 * std::pow(1.2, 6.5)), 7);
  const ScalePyramid q = ScalePyramid::Make(4, 2.0);
  EXPECT_EQ(q.PredictLevel(1.0, 3.0), 2);  // log2(3) = 1.58
  EXPECT_EQ(q.PredictLevel(1.0, 7.9), 3);
}

TEST(ScalePyramid, PredictLevelClampsToThePyramid) {
  const ScalePyramid p = ScalePyramid::Make(8, 1.2);
  EXPECT_EQ(p.PredictLevel(5.0, 2.0), 0);  // farther than max_distance
  EXPECT_EQ(p.PredictLevel(1e6, 1e-3), 0);
  EXPECT_EQ(p.PredictLevel(1.0, 1e6), 7);  // far closer than the reference: the top level
  EXPECT_EQ(p.PredictLevel(1e-100, 1e100), 7);
  const ScalePyramid one = ScalePyramid::Make(1, 1.2);
  EXPECT_EQ(one.PredictLevel(1.0, 100.0), 0);
}

// The limits of the clamp: distance -> 0 sends log(max / distance) to +inf (the top level), max_distance = 0
// (a point whose range was never set) to -inf (level 0). The value must be clamped before it is cast to int:
// converting an infinite double to int is undefined behaviour, and on x86 it yields INT_MIN, i.e. level 0.
TEST(ScalePyramid, PredictLevelClampsInfiniteRatios) {
  const ScalePyramid p = ScalePyramid::Make(8, 1.2);
  EXPECT_EQ(p.PredictLevel(0.0, 2.0), 7) << "a camera at the point sees it at the top level";
  EXPECT_EQ(p.PredictLevel(1e-320, 2.0), 7) << "denormal distance, ratio overflows to +inf";
  EXPECT_EQ(p.PredictLevel(2.0, 0.0), 0);
}

// A point observed again from (just about) its reference distance d_ref, with max_distance = d_ref s^l as
// UpdatePointGeometry sets it, is predicted at the level it was extracted at; a hair closer, one level up. (At
// exactly d_ref, log(s^l) / log(s) rounds to l + 1 ulp for some l and ceil gives l + 1; ORB-SLAM has the same
// measure-zero boundary, so it is not asserted.)
TEST(ScalePyramid, PredictLevelRoundTripsTheReferenceLevel) {
  const ScalePyramid p = ScalePyramid::Make(8, 1.2);
  for (const double d : {0.3, 1.0, 2.7, 13.0}) {
    for (int l = 0; l < 8; ++l) {
      EXPECT_EQ(p.PredictLevel(d * (1 + 1e-9), d * p.scale[l]), l) << "d " << d << " level " << l;
      EXPECT_EQ(p.PredictLevel(d * (1 - 1e-9), d * p.scale[l]), std::min(l + 1, 7)) << "d " << d << " level " << l;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// BuildFeatureGrid

constexpr ImageBounds kBounds{0.0, 752.0, 0.0, 480.0};
constexpr ImageBounds kOffsetBounds{-20.5, 770.25, -10.25, 490.75};  // undistorted bounds of a barrel lens

int ExpectedCell(const ImageBounds& b, const Eigen::Vector2d& u) {
  if (!(u.x() >= b.min_x && u.x() < b.max_x && u.y() >= b.min_y && u.y() < b.max_y)) return -1;
  const int c = static_cast<int>(std::floor((u.x() - b.min_x) / (b.max_x - b.min_x) * FeatureGrid::kCols));
  const int r = static_cast<int>(std::floor((u.y() - b.min_y) / (b.max_y - b.min_y) * FeatureGrid::kRows));
  return r * FeatureGrid::kCols + c;
}

void ExpectGridHolds(const ImageBounds& b, const std::vector<Eigen::Vector2d>& pts, const FeatureGrid& g) {
  constexpr int kCells = FeatureGrid::kCols * FeatureGrid::kRows;
  ASSERT_EQ(g.cell_start.size(), static_cast<std::size_t>(kCells + 1));
  EXPECT_EQ(g.cell_start[0], 0u);
  EXPECT_EQ(g.cell_start[kCells], g.cell_index.size());
  std::vector<std::vector<std::uint32_t>> expected(kCells);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int c = ExpectedCell(b, pts[i]);
    if (c >= 0) expected[c].push_back(static_cast<std::uint32_t>(i));
  }
  for (int c = 0; c < kCells; ++c) {
    ASSERT_LE(g.cell_start[c], g.cell_start[c + 1]) << "cell " << c;
    const std::vector<std::uint32_t> got(g.cell_index.begin() + g.cell_start[c],
                                         g.cell_index.begin() + g.cell_start[c + 1]);
    EXPECT_EQ(got, expected[c]) << "cell " << c;  // ascending, since expected is built in index order
  }
}

std::vector<Eigen::Vector2d> RandomPoints(const ImageBounds& b, int n, double margin, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(b.min_x - margin, b.max_x + margin), uy(b.min_y - margin, b.max_y + margin);
  std::vector<Eigen::Vector2d> pts(n);
  for (auto& u : pts) u = Eigen::Vector2d(ux(rng), uy(rng));
  return pts;
}

TEST(FeatureGrid, CellsHoldTheirPointsInIndexOrderAndSkipPointsOutside) {
  for (const ImageBounds& b : {kBounds, kOffsetBounds}) {
    std::vector<Eigen::Vector2d> pts = RandomPoints(b, 3000, 25.0, 11);
    // The corners and edges: min is inside, max is outside.
    pts.emplace_back(b.min_x, b.min_y);
    pts.emplace_back(b.max_x, b.min_y);
    pts.emplace_back(b.min_x, b.max_y);
    pts.emplace_back(b.max_x - 1e-9, b.max_y - 1e-9);
    pts.emplace_back(b.min_x - 1e-9, 100.0);
    FeatureGrid g;
    std::vector<std::uint32_t> scratch;
    BuildFeatureGrid(b, pts, &g, &scratch);
    EXPECT_DOUBLE_EQ(g.inv_cell_width, FeatureGrid::kCols / (b.max_x - b.min_x));
    EXPECT_DOUBLE_EQ(g.inv_cell_height, FeatureGrid::kRows / (b.max_y - b.min_y));
    ExpectGridHolds(b, pts, g);
    int col = -1, row = -1;
    ASSERT_TRUE(g.CellOf(b.min_x, b.min_y, &col, &row));
    EXPECT_EQ(col, 0);
    EXPECT_EQ(row, 0);
    ASSERT_TRUE(g.CellOf(b.max_x - 1e-9, b.max_y - 1e-9, &col, &row));
    EXPECT_EQ(col, FeatureGrid::kCols - 1);
    EXPECT_EQ(row, FeatureGrid::kRows - 1);
    EXPECT_FALSE(g.CellOf(b.max_x, b.min_y, &col, &row));
    EXPECT_FALSE(g.CellOf(b.min_x, b.max_y, &col, &row));
    EXPECT_FALSE(g.CellOf(b.min_x - 1e-9, b.min_y, &col, &row));
  }
}

TEST(FeatureGrid, RebuildingWithFewerPointsLeavesNothingStale) {
  FeatureGrid g;
  std::vector<std::uint32_t> scratch;
  const std::vector<Eigen::Vector2d> many = RandomPoints(kBounds, 2000, 0.0, 3);
  BuildFeatureGrid(kBounds, many, &g, &scratch);
  const std::vector<Eigen::Vector2d> few = RandomPoints(kBounds, 7, 10.0, 4);
  BuildFeatureGrid(kBounds, few, &g, &scratch);
  ExpectGridHolds(kBounds, few, g);
  BuildFeatureGrid(kBounds, {}, &g, &scratch);
  EXPECT_TRUE(g.cell_index.empty());
  EXPECT_EQ(g.cell_start.back(), 0u);
}

TEST(FeatureGrid, NonFinitePointsAreOutside) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Eigen::Vector2d> pts{{nan, 10.0}, {10.0, nan}, {inf, 10.0}, {-inf, 10.0}, {1e30, 1e30}, {5.0, 5.0}};
  FeatureGrid g;
  std::vector<std::uint32_t> scratch;
  BuildFeatureGrid(kBounds, pts, &g, &scratch);
  ASSERT_EQ(g.cell_index.size(), 1u);
  EXPECT_EQ(g.cell_index[0], 5u);
}

// ---------------------------------------------------------------------------------------------------------------
// FeaturesInArea

FrameFeatures MakeFeatures(const ImageBounds& b, const std::vector<Eigen::Vector2d>& pts,
                           const std::vector<int>& levels) {
  FrameFeatures f;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    kernels::orb::Keypoint kp;
    kp.x = static_cast<float>(pts[i].x());
    kp.y = static_cast<float>(pts[i].y());
    kp.level = levels[i];
    f.keypoints.push_back(kp);
    f.undistorted.push_back(pts[i]);
  }
  f.descriptors.assign(32 * pts.size(), 0);
  std::vector<std::uint32_t> scratch;
  BuildFeatureGrid(b, f.undistorted, &f.grid, &scratch);
  return f;
}

// The contract: gridded (inside the bounds), level in [min_level, max_level] (max_level < 0: any), and strictly
// within radius in both axes.
std::vector<int> BruteForce(const ImageBounds& b, const FrameFeatures& f, double x, double y, double r, int min_level,
                            int max_level) {
  std::vector<int> out;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (ExpectedCell(b, f.undistorted[i]) < 0) continue;
    const int l = f.level(i);
    if (l < min_level || (max_level >= 0 && l > max_level)) continue;
    if (std::abs(f.undistorted[i].x() - x) < r && std::abs(f.undistorted[i].y() - y) < r)
      out.push_back(static_cast<int>(i));
  }
  return out;
}

TEST(FeaturesInArea, MatchesABruteForceSearchEverywhereIncludingTheBorders) {
  for (const ImageBounds& b : {kBounds, kOffsetBounds}) {
    const std::vector<Eigen::Vector2d> pts = RandomPoints(b, 2500, 15.0, 21);
    std::mt19937 rng(22);
    std::vector<int> levels(pts.size());
    for (int& l : levels) l = static_cast<int>(rng() % 8);
    const FrameFeatures f = MakeFeatures(b, pts, levels);
    std::vector<Eigen::Vector2d> queries = RandomPoints(b, 300, 40.0, 23);
    for (const double x : {b.min_x, b.max_x}) {
      for (const double y : {b.min_y, b.max_y}) queries.emplace_back(x, y);
    }
    queries.emplace_back(b.min_x - 0.001, 0.5 * (b.min_y + b.max_y));
    queries.emplace_back(b.max_x + 3.0, b.max_y + 3.0);
    const std::vector<std::pair<int, int>> filters{{0, -1}, {0, 0}, {2, -1}, {1, 3}, {7, 7}, {3, 2}};
    std::vector<int> got;
    int nonempty = 0;
    for (const Eigen::Vector2d& q : queries) {
      for (const double r : {0.5, 3.0, 11.75, 40.0, 150.0}) {
        for (const auto& [lo, hi] : filters) {
          f.FeaturesInArea(q.x(), q.y(), r, lo, hi, &got);
          std::sort(got.begin(), got.end());
          const std::vector<int> want = BruteForce(b, f, q.x(), q.y(), r, lo, hi);
          ASSERT_EQ(got, want) << "query (" << q.x() << ", " << q.y() << ") r " << r << " levels [" << lo << ", " << hi
                               << "]";
          nonempty += !want.empty();
        }
      }
    }
    EXPECT_GT(nonempty, 3000);  // the comparison is not vacuous
  }
}

TEST(FeaturesInArea, RadiusIsStrictInTheMaxNorm) {
  const FrameFeatures f = MakeFeatures(kBounds, {{100, 100}, {103, 103}, {97, 100}, {100, 96.9}}, {0, 0, 0, 0});
  std::vector<int> got;
  f.FeaturesInArea(100, 100, 3.0, 0, -1, &got);
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<int>{0}));  // (103, 103) and (97, 100) lie exactly at the radius: out
  f.FeaturesInArea(100, 100, 3.2, 0, -1, &got);
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<int>{0, 1, 2, 3}));  // max-norm: the diagonal (3, 3) is in, not Euclidean 4.24
}

TEST(FeaturesInArea, CornersAndQueriesOutsideTheImage) {
  const FrameFeatures f = MakeFeatures(kBounds, {{0, 0}, {751.5, 479.5}, {760, 100}, {-2, 300}}, {0, 1, 0, 0});
  std::vector<int> got;
  f.FeaturesInArea(0, 0, 1.0, 0, -1, &got);
  EXPECT_EQ(got, (std::vector<int>{0}));
  f.FeaturesInArea(-5, -5, 6.0, 0, -1, &got);  // centred outside, reaching in
  EXPECT_EQ(got, (std::vector<int>{0}));
  f.FeaturesInArea(752, 480, 1.0, 0, -1, &got);  // the far corner itself
  EXPECT_EQ(got, (std::vector<int>{1}));
  f.FeaturesInArea(752, 480, 1.0, 0, 0, &got);  // ... at level 1 only
  EXPECT_TRUE(got.empty());
  // Keypoints outside the bounds are in no cell, so never returned however close.
  f.FeaturesInArea(758, 100, 5.0, 0, -1, &got);
  EXPECT_TRUE(got.empty());
  f.FeaturesInArea(-1, 300, 3.0, 0, -1, &got);
  EXPECT_TRUE(got.empty());
  // Windows wholly outside the image.
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{900, 240}, {-900, 240}, {300, -500}, {300, 1e5}}) {
    got.assign(3, 42);
    f.FeaturesInArea(x, y, 10.0, 0, -1, &got);
    EXPECT_TRUE(got.empty()) << x << ", " << y;
  }
  // The whole image at once.
  f.FeaturesInArea(376, 240, 1e4, 0, -1, &got);
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<int>{0, 1}));
}

TEST(FeaturesInArea, ClearsTheOutputAndAnswersNothingWithoutAGrid) {
  FrameFeatures empty;
  std::vector<int> got{1, 2, 3};
  empty.FeaturesInArea(10, 10, 100, 0, -1, &got);
  EXPECT_TRUE(got.empty());
  const FrameFeatures f = MakeFeatures(kBounds, {{10, 10}}, {4});
  got = {7, 7};
  f.FeaturesInArea(10, 10, 2, 0, -1, &got);
  EXPECT_EQ(got, (std::vector<int>{0}));
  f.FeaturesInArea(10, 10, 2, 5, -1, &got);
  EXPECT_TRUE(got.empty());
  f.FeaturesInArea(10, 10, 2, 4, 4, &got);
  EXPECT_EQ(got, (std::vector<int>{0}));
  const FrameFeatures copy = f;  // a keyframe's copy answers the same
  copy.FeaturesInArea(10, 10, 2, 0, -1, &got);
  EXPECT_EQ(got, (std::vector<int>{0}));
}

}  // namespace
}  // namespace attslam::frontend
