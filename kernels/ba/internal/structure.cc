#include "kernels/ba/internal/structure.h"

#include <algorithm>
#include <cmath>

namespace attslam::kernels::ba::internal {

std::int64_t Structure::NumBlockPairs() const {
  return dense
             ? static_cast<std::int64_t>(block_camera.size()) * (static_cast<std::int64_t>(block_camera.size()) + 1) / 2
             : static_cast<std::int64_t>(col_rows.size());
}

void BuildStructure(const Problem& problem, bool sparse_layout, Structure* out) {
  Structure& s = *out;
  s.max_obs_per_point = 0;
  s.num_free_points = 0;
  s.block_camera.clear();
  s.diag_offset.clear();
  s.pair_begin.clear();
  s.pair_offset.clear();
  s.col_begin.clear();
  s.col_rows.clear();
  s.col_offset.clear();
  s.model = problem.model;
  s.cam_dim = CameraBlockSize(problem.model);
  const int num_points = static_cast<int>(problem.points.size());
  const int num_cameras = static_cast<int>(problem.cameras.size());

  // Bucket the active observations by point (counting sort), then order each bucket by camera so that the pairs
  // (a < b) of a point always have camera(a) <= camera(b): their block is in the upper triangle.
  s.point_begin.assign(num_points + 1, 0);
  for (const Observation& o : problem.observations) {
    if (!o.outlier) ++s.point_begin[o.point + 1];
  }
  for (int j = 0; j < num_points; ++j) s.point_begin[j + 1] += s.point_begin[j];
  s.obs.resize(s.point_begin[num_points]);
  std::vector<int> fill(s.point_begin.begin(), s.point_begin.end() - 1);
  for (int i = 0; i < static_cast<int>(problem.observations.size()); ++i) {
    const Observation& o = problem.observations[i];
    if (o.outlier) continue;
    ObservationRecord& r = s.obs[fill[o.point]++];
    r.camera = o.camera;
    r.point = o.point;
    r.original = i;
    r.u = o.uv.x();
    r.v = o.uv.y();
    r.information = o.information;
    r.info_weight = o.information * o.weight;
    r.sqrt_info_weight = std::sqrt(r.info_weight);
  }
  s.point_free.assign(num_points, 0);
  for (int j = 0; j < num_points; ++j) {
    const int b = s.point_begin[j], e = s.point_begin[j + 1];
    std::sort(s.obs.begin() + b, s.obs.begin() + e, [](const ObservationRecord& x, const ObservationRecord& y) {
      return x.camera != y.camera ? x.camera < y.camera : x.original < y.original;
    });
    s.max_obs_per_point = std::max(s.max_obs_per_point, e - b);
    if (!problem.points[j].fixed && e > b) {
      s.point_free[j] = 1;
      ++s.num_free_points;
    }
  }

  s.cam_block.assign(num_cameras, -1);
  for (int c = 0; c < num_cameras; ++c) {
    if (problem.cameras[c].fixed) continue;
    s.cam_block[c] = static_cast<int>(s.block_camera.size());
    s.block_camera.push_back(c);
  }
  const int nb = static_cast<int>(s.block_camera.size());
  s.dim = nb * s.cam_dim;
  const std::int64_t block_size = static_cast<std::int64_t>(s.cam_dim) * s.cam_dim;

  s.dense = !sparse_layout;
  if (s.dense) {
    s.ld = s.dim;
    s.values_size = static_cast<std::int64_t>(s.dim) * s.dim;
    return;
  }

  // Sparse layout: the structurally non-zero upper blocks, per block column.
  s.ld = s.cam_dim;
  std::vector<std::vector<int>> rows_of_col(nb);
  for (int b = 0; b < nb; ++b) rows_of_col[b].push_back(b);
  std::vector<int> blocks;
  for (int j = 0; j < num_points; ++j) {
    if (!s.point_free[j]) continue;
    blocks.clear();
    for (int k = s.point_begin[j]; k < s.point_begin[j + 1]; ++k) {
      const int blk = s.cam_block[s.obs[k].camera];
      if (blk >= 0) blocks.push_back(blk);
    }
    for (std::size_t a = 0; a < blocks.size(); ++a) {
      for (std::size_t b = a + 1; b < blocks.size(); ++b) rows_of_col[blocks[b]].push_back(blocks[a]);
    }
  }
  s.col_begin.assign(nb + 1, 0);
  for (int b = 0; b < nb; ++b) {
    std::vector<int>& rows = rows_of_col[b];
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    s.col_begin[b + 1] = s.col_begin[b] + static_cast<int>(rows.size());
  }
  s.col_rows.reserve(s.col_begin[nb]);
  s.col_offset.reserve(s.col_begin[nb]);
  s.diag_offset.assign(nb, 0);
  std::int64_t offset = 0;
  for (int b = 0; b < nb; ++b) {
    for (int row : rows_of_col[b]) {
      s.col_rows.push_back(row);
      s.col_offset.push_back(offset);
      if (row == b) s.diag_offset[b] = offset;
      offset += block_size;
    }
  }
  s.values_size = offset;

  // Pair offsets of every point, found once by binary search in the sorted block column.
  auto find_offset = [&s](int row, int col) {
    const auto first = s.col_rows.begin() + s.col_begin[col];
    const auto last = s.col_rows.begin() + s.col_begin[col + 1];
    return s.col_offset[std::lower_bound(first, last, row) - s.col_rows.begin()];
  };
  s.pair_begin.assign(num_points + 1, 0);
  for (int j = 0; j < num_points; ++j) {
    s.pair_begin[j + 1] = s.pair_begin[j];
    if (!s.point_free[j]) continue;
    blocks.clear();
    for (int k = s.point_begin[j]; k < s.point_begin[j + 1]; ++k) {
      const int blk = s.cam_block[s.obs[k].camera];
      if (blk >= 0) blocks.push_back(blk);
    }
    for (std::size_t a = 0; a < blocks.size(); ++a) {
      for (std::size_t b = a + 1; b < blocks.size(); ++b) s.pair_offset.push_back(find_offset(blocks[a], blocks[b]));
    }
    s.pair_begin[j + 1] = static_cast<std::int64_t>(s.pair_offset.size());
  }
}

}  // namespace attslam::kernels::ba::internal
