// The sparsity structure of one BA problem, built once per solve: active observations grouped by point, the free
// camera blocks of the reduced camera system and the layout of that system's values.
//
// Reduced camera system S (n_c x n_c blocks of C x C, C = camera block size). Only the upper block triangle
// (row block <= column block) is accumulated. Two layouts:
//   dense   S is one column-major N x N matrix (N = n_c C); block (a, b) starts at b C N + a C, leading dim N.
//   sparse  only the blocks that are structurally non-zero (a == b, or cameras a and b see a common free point),
//           each a contiguous column-major C x C array; leading dimension C. The offset of the block of every
//           pair of free-camera observations of a point is precomputed (pair_offset), so the per-point Schur
//           update writes straight into its block without a search.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/ba/problem.h"

namespace attslam::kernels::ba::internal {

struct ObservationRecord {
  int camera = 0;
  int point = 0;
  int original = 0;  // index into Problem::observations
  double u = 0.0, v = 0.0;
  double information = 1.0;  // info (unweighted chi^2)
  double info_weight = 1.0;  // w * info
  double sqrt_info_weight = 1.0;
};

struct Structure {
  CameraModel model = CameraModel::kPinhole;
  int cam_dim = 6;

  std::vector<ObservationRecord> obs;  // active observations, sorted by (point, camera)
  std::vector<int> point_begin;        // obs of point j: [point_begin[j], point_begin[j + 1])
  int max_obs_per_point = 0;

  std::vector<int> cam_block;     // camera -> free block index, -1 when fixed
  std::vector<int> block_camera;  // free block -> camera
  std::vector<char> point_free;   // free and observed at least once
  int num_free_points = 0;
  int dim = 0;  // N = number of free camera blocks * cam_dim

  bool dense = true;
  int ld = 0;  // leading dimension of a block in `values`
  std::int64_t values_size = 0;
  std::vector<std::int64_t> diag_offset;  // per free block (sparse layout)
  // Sparse layout: for point j, the pairs (a < b) of its free-camera observations in order, at
  // pair_offset[pair_begin[j] ...].
  std::vector<std::int64_t> pair_begin;
  std::vector<std::int64_t> pair_offset;
  // Sparse layout, block column view of the upper triangle: column block b holds row blocks
  // col_rows[col_begin[b] .. col_begin[b + 1]) (ascending, the last one is b itself) at col_offset[...].
  std::vector<int> col_begin;
  std::vector<int> col_rows;
  std::vector<std::int64_t> col_offset;

  std::int64_t BlockOffset(int row_block, int col_block) const {
    return static_cast<std::int64_t>(col_block) * cam_dim * ld + static_cast<std::int64_t>(row_block) * cam_dim;
  }
  std::int64_t DiagOffset(int block) const { return dense ? BlockOffset(block, block) : diag_offset[block]; }
  std::int64_t NumBlockPairs() const;  // structurally non-zero upper blocks (sparse layout)
};

// Builds the structure of the active (non-outlier) observations into *out, reusing its storage. `sparse_layout`
// selects the layout of S. The problem must have passed ValidateProblem.
void BuildStructure(const Problem& problem, bool sparse_layout, Structure* out);

}  // namespace attslam::kernels::ba::internal
