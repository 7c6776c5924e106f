#include "kernels/orb/orb_level.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace attslam::kernels::orb {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::ptrdiff_t AlignedStride(int width) {
  return (static_cast<std::ptrdiff_t>(width) + 31) / 32 * 32;
}

// Reflect-101 row index for the 7x7 smoothing (height >= 4).
int Reflect101(int i, int n) {
  if (i < 0) return -i;
  if (i >= n) return 2 * n - 2 - i;
  return i;
}

// ORB-SLAM's grid over the FAST area: the area [e - 3, w - e + 3) of `extent` = w - 2e + 6 pixels is cut into
// floor(extent / cell) cells of ceil(extent / cells) px; a cell detects in its own span shifted by 3 px, clipped to
// [e, w - e). Writes the detection boundaries, first = e and last = w - e.
void CellBoundaries(int size, int edge, int cell, std::vector<int>* bounds) {
  const int extent = size - 2 * edge + 6;
  const int cells = std::max(1, extent / cell);
  const int step = (extent + cells - 1) / cells;
  bounds->clear();
  for (int i = 0; i < cells; ++i) {
    const int b = edge + i * step;
    if (b >= size - edge) break;
    bounds->push_back(b);
  }
  bounds->push_back(size - edge);
}

// FAST over the level with ORB-SLAM's per-cell threshold: one pass keeps scores above min_fast; a cell then uses
// ini_fast unless nothing in it scores above ini_fast, and the threshold pass zeroes scores at or below the cell's
// threshold. (A first pass at ini_fast with a recomputation of the fallback cells was tried: on EuRoC about half of
// the cells fall back, so it cost more than it saved.)
void FastStage(const OrbKernels& k, const OrbExtractorOptions& o, LevelScratch* scratch, OrbLevel* L) {
  const int w = L->info.width, h = L->info.height, e = o.edge_threshold;
  const int x_begin = e, x_end = w - e;
  std::uint8_t* score = scratch->score.data();
  const std::ptrdiff_t ss = L->scratch_stride;
  // The scratch holds an earlier level's scores: zero the one-pixel ring around the detection area, which is all
  // the 3x3 suppression reads outside it, so the suppression needs no border test.
  std::fill_n(score + (e - 1) * ss + e - 1, x_end - x_begin + 2, std::uint8_t{0});
  std::fill_n(score + (h - e) * ss + e - 1, x_end - x_begin + 2, std::uint8_t{0});
  for (int y = e; y < h - e; ++y) {
    score[y * ss + e - 1] = 0;
    score[y * ss + x_end] = 0;
  }
  for (int y = e; y < h - e; ++y) {
    k.fast9_score_row(L->image + y * L->stride, L->stride, x_begin, x_end, o.min_fast, score + y * ss);
  }
  if (o.min_fast < o.ini_fast) {
    for (std::size_t i = 0; i + 1 < L->cell_y.size(); ++i) {
      const int y0 = L->cell_y[i], y1 = L->cell_y[i + 1];
      k.column_max(score + y0 * ss, ss, y1 - y0, x_begin, x_end, L->column_max.data());
      bool any_strong = false;
      for (std::size_t j = 0; j + 1 < L->cell_x.size(); ++j) {
        const int x0 = L->cell_x[j], x1 = L->cell_x[j + 1];
        const bool strong = *std::max_element(L->column_max.begin() + x0, L->column_max.begin() + x1) > o.ini_fast;
        std::fill(L->thresholds.begin() + x0, L->thresholds.begin() + x1,
                  static_cast<std::uint8_t>(strong ? o.ini_fast : o.min_fast));
        any_strong |= strong;
      }
      if (!any_strong) continue;  // every cell of the row at min_fast: the scores are thresholded already
      for (int y = y0; y < y1; ++y) k.threshold_row(score + y * ss, L->thresholds.data(), x_begin, x_end);
    }
  }
  L->candidates.clear();
  for (int y = e; y < h - e; ++y) {
    const std::uint8_t* row = score + y * ss;
    const int n = k.nms3x3_row(row, ss, x_begin, x_end, L->xs.data());
    for (int i = 0; i < n; ++i) {
      const std::uint16_t x = L->xs[static_cast<std::size_t>(i)];
      L->candidates.push_back({x, static_cast<std::uint16_t>(y), row[x]});
    }
  }
}

void OrientStage(const OrbKernels& k, OrbLevel* L) {
  const std::size_t n = L->selected.size();
  L->xy.resize(2 * n);
  L->moments.resize(2 * n);
  L->jobs.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const FastCandidate& c = L->candidates[static_cast<std::size_t>(L->selected[i])];
    L->xy[2 * i] = c.x;
    L->xy[2 * i + 1] = c.y;
  }
  k.moments(L->image, L->stride, L->xy.data(), static_cast<int>(n), L->moments.data());
  const float scale = L->info.scale;
  L->keypoints.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const FastCandidate& c = L->candidates[static_cast<std::size_t>(L->selected[i])];
    // The same scalar code for every ISA, so angles and the Q14 rotation agree bit for bit. The steering uses the
    // centroid direction itself, (c, s) = 2^14 (m10, m01) / |m| (= cos and sin of the angle, without trigonometry).
    const std::int32_t m10 = L->moments[2 * i], m01 = L->moments[2 * i + 1];
    float angle = std::atan2(static_cast<float>(m01), static_cast<float>(m10)) * (180.0f / std::numbers::pi_v<float>);
    if (angle < 0.0f) angle += 360.0f;
    if (angle >= 360.0f) angle = 0.0f;
    const double norm = std::sqrt(static_cast<double>(m10) * m10 + static_cast<double>(m01) * m01);
    std::int32_t cq = 1 << kRotationShift, sq = 0;  // a flat patch (no centroid direction) is not rotated
    if (norm > 0.0) {
      // In double: m10 * 2^14 overflows int32 once |m10| > 131071, which high-contrast patches reach.
      cq = static_cast<std::int32_t>(std::lround(static_cast<double>(m10) * (1 << kRotationShift) / norm));
      sq = static_cast<std::int32_t>(std::lround(static_cast<double>(m01) * (1 << kRotationShift) / norm));
    }
    L->jobs[i] = {c.x, c.y, cq, sq};
    Keypoint& kp = L->keypoints[i];
    kp.x = (static_cast<float>(c.x) + 0.5f) * scale - 0.5f;
    kp.y = (static_cast<float>(c.y) + 0.5f) * scale - 0.5f;
    kp.size = static_cast<float>(kPatchSize) * scale;
    kp.angle = angle;
    kp.response = static_cast<float>(c.score);
    kp.level = -1;  // set by the caller, which knows the index
  }
}

// |dx|, |dy| of a rotated test point (orb_pattern.h).
constexpr int kBriefRadius = 19;

// The descriptor reads the smoothed level within kBriefRadius of keypoints, which lie in [e, w - e) x [e, h - e):
// only rows and columns within e - kBriefRadius of the border are smoothed. A column window that starts inside the
// image reflects at its own edge, so it starts 3 px (the kernel radius) before the first column read.
void BlurStage(const OrbKernels& k, const OrbExtractorOptions& o, LevelScratch* scratch, OrbLevel* L) {
  const int w = L->info.width, h = L->info.height, margin = o.edge_threshold - kBriefRadius;
  const int x0 = std::max(0, margin - 3), x1 = std::min(w, w - margin + 3);
  const int y0 = std::max(0, margin), y1 = std::min(h, h - margin);
  const std::uint8_t* rows[7];
  for (int y = y0; y < y1; ++y) {
    for (int j = 0; j < 7; ++j) rows[j] = L->image + Reflect101(y + j - 3, h) * L->stride + x0;
    k.gauss7_row(rows, x1 - x0, scratch->blur_tmp.data(), scratch->blurred.data() + y * L->scratch_stride + x0);
  }
}

}  // namespace

void AllocateLevel(const OrbExtractorOptions& o, const OrbLevel* previous, OrbLevel* L) {
  const int w = L->info.width, h = L->info.height;
  if (previous != nullptr) {
    L->stride = AlignedStride(w);
    L->storage.assign(static_cast<std::size_t>(L->stride * h), 0);
    L->image = L->storage.data();
    L->plan = BuildResizePlan(previous->info.width, previous->info.height, w, h);
    L->h_rows.assign(2 * static_cast<std::size_t>(AlignedStride(w)), 0);
  }
  L->keypoints.clear();
  L->descriptors.clear();
  if (!L->info.used) return;
  L->scratch_stride = AlignedStride(w);
  CellBoundaries(w, o.edge_threshold, o.cell_size, &L->cell_x);
  CellBoundaries(h, o.edge_threshold, o.cell_size, &L->cell_y);
  L->column_max.assign(static_cast<std::size_t>(w), 0);
  L->thresholds.assign(static_cast<std::size_t>(w), 0);
  L->xs.assign(static_cast<std::size_t>(w / 2 + 16), 0);
  // Capacity for a typical frame up front; a denser frame grows these once and keeps the capacity.
  const std::size_t budget = static_cast<std::size_t>(L->info.budget) + 8;
  L->candidates.reserve(std::max<std::size_t>(budget * 16, static_cast<std::size_t>(w * h / 64)));
  L->selected.reserve(budget);
  L->xy.reserve(2 * budget);
  L->moments.reserve(2 * budget);
  L->jobs.reserve(budget);
  L->keypoints.reserve(budget);
  L->descriptors.reserve(32 * budget);
}

void AllocateScratch(int width, int height, LevelScratch* scratch) {
  const std::size_t area = static_cast<std::size_t>(AlignedStride(width) * height);
  scratch->score.assign(area, 0);
  scratch->blurred.assign(area + 32, 0);
  scratch->blur_tmp.assign(static_cast<std::size_t>(width + 6), 0);
}

void ResizeLevel(const OrbKernels& k, const OrbLevel& previous, OrbLevel* L) {
  const ResizePlan& p = L->plan;
  const std::ptrdiff_t hs = AlignedStride(p.dst_w);
  std::int16_t* slot[2] = {L->h_rows.data(), L->h_rows.data() + hs};
  int key[2] = {-1, -1};
  auto row = [&](int r, int keep) -> const std::int16_t* {
    if (key[0] == r) return slot[0];
    if (key[1] == r) return slot[1];
    const int victim = key[0] == keep ? 1 : 0;
    k.resize_h_row(previous.image + r * previous.stride, p, slot[victim]);
    key[victim] = r;
    return slot[victim];
  };
  std::uint8_t* dst = L->storage.data();
  for (int y = 0; y < p.dst_h; ++y) {
    const int y0 = p.y0[static_cast<std::size_t>(y)], y1 = p.y1[static_cast<std::size_t>(y)];
    const std::int16_t* h0 = row(y0, y1);
    const std::int16_t* h1 = row(y1, y0);
    k.resize_v_row(h0, h1, p.wy[static_cast<std::size_t>(y)], p.dst_w, dst + y * L->stride);
  }
}

void ProcessLevel(const OrbKernels& k, const OrbExtractorOptions& o, LevelScratch* scratch, OrbLevel* L) {
  LevelTimes& t = L->times;
  t = {t.pyramid_ms};
  L->keypoints.clear();
  L->descriptors.clear();
  if (!L->info.used || L->info.budget <= 0) return;
  auto t0 = Clock::now();
  FastStage(k, o, scratch, L);
  t.fast_ms = MsSince(t0);

  t0 = Clock::now();
  const int e = o.edge_threshold;
  const int regions = static_cast<int>(std::lround(static_cast<double>(o.regions_per_feature) * L->info.budget));
  // Grows the distributor's buffers in the frame the candidate list grew in (a no-op otherwise), so a frame no
  // denser than any before it allocates in neither.
  L->distributor.Reserve(static_cast<int>(L->candidates.capacity()));
  L->distributor.Distribute(L->candidates.data(), static_cast<int>(L->candidates.size()), e - 3, e - 3,
                            L->info.width - e + 3, L->info.height - e + 3, std::max(regions, L->info.budget),
                            &L->selected, L->info.budget);
  t.distribute_ms = MsSince(t0);
  if (L->selected.empty()) return;

  t0 = Clock::now();
  OrientStage(k, L);
  t.orient_ms = MsSince(t0);

  t0 = Clock::now();
  BlurStage(k, o, scratch, L);
  t.blur_ms = MsSince(t0);

  t0 = Clock::now();
  L->descriptors.resize(32 * L->jobs.size());
  k.brief(scratch->blurred.data(), L->scratch_stride, L->jobs.data(), static_cast<int>(L->jobs.size()),
          L->descriptors.data());
  t.describe_ms = MsSince(t0);
}

}  // namespace attslam::kernels::orb
