// Spatial distribution of FAST candidates: ORB-SLAM's quadtree, which keeps the strongest corner per region.
//
// The region is split into ~square initial nodes, then every node holding more than one candidate is split into
// four (halves rounded up), until there are at least `target` nodes or no node can be split. When a full round of
// splits would overshoot the target, nodes are split one at a time, the most populated first (ties: the node
// created first), stopping as soon as the target is reached (so a level may end up to 3 nodes over it, as in
// ORB-SLAM). Each node then keeps its candidate of highest score, the earliest in row-major order on ties; when
// more than `keep` nodes remain, only the `keep` strongest of those winners (same order) are kept. Pure scalar
// code: every ISA shares it.
//
// How it runs: the first levels of the tree depend on the region's size alone, so one pass bins every candidate
// into the cells of a fixed depth (count and best key per cell, cells numbered in the tree's own quadrant order)
// and sums them up a pyramid to the initial nodes. Full rounds of splits then only count cells, and the one-at-a-time
// round is a counting sort of the cells by population: the per-cell loops have no branch that depends on where
// the candidates are (mispredicted node-by-node branches cost more than the arithmetic on real frames). Input that
// needs the tree below the binned depth (dense clusters) runs the node-by-node tree instead, from the same bins; both
// give the same result (tests compare them with a plain ORB-SLAM quadtree).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace attslam::kernels::orb {

struct FastCandidate {
  std::uint16_t x = 0, y = 0;  // level pixels
  std::uint8_t score = 0;      // FAST-9 score (Fast9ScoreRowFn)
};

// Owns its scratch so repeated calls on frames of one size do not allocate once warmed up.
class QuadtreeDistributor {
 public:
  // Candidates must lie in [min_x, max_x) x [min_y, max_y). Writes the indices of the kept candidates, increasing,
  // to *selected (cleared first). keep < 0 keeps every node's winner.
  void Distribute(const FastCandidate* candidates, int count, int min_x, int min_y, int max_x, int max_y, int target,
                  std::vector<int>* selected, int keep = -1);
  // Capacity for up to `candidates` candidates per call, so that calls up to that many do not allocate once the
  // region size has been seen (a larger call grows the buffers once; a dense cluster may grow the general tree's
  // node lists once).
  void Reserve(int candidates);

 private:
  // The cell tables of one region size and target. Cells of depth d (columns x 4^d, in quadrant order within each
  // column: cell z splits into 4z..4z+3) are [offset[d], offset[d + 1]) of the pyramid arrays.
  struct CellGrid {
    int width = -1, height = -1, columns = 0, depth = 0;  // depth: the binned one
    std::vector<std::int32_t> column_bound;               // columns + 1 x bounds of the initial nodes
    std::vector<std::uint32_t> x_code, y_code;            // binned cell of (x, y) = x_code[x] + y_code[y]
    std::vector<std::int32_t> offset;
    std::vector<std::uint8_t> unit;  // per pyramid cell: at most 1x1 px, so it never splits
    int cells(int d) const { return columns << (2 * d); }
  };
  // The general tree's nodes; one down to the binned depth is a run of binned cells and moves no key.
  struct Node {
    int x0, y0, x1, y1;  // half-open bounds relative to (min_x, min_y)
    int begin, end;      // its candidates: range of buffer_[buffer] (in binned-cell order)
    int buffer;          // which of the two key buffers holds the node's keys
    int cell0, cell1;    // binned cells [cell0, cell1) of a node down to the binned depth; -1 below it
    int count() const { return end - begin; }
    bool Expandable() const { return count() > 1 && (x1 - x0 > 1 || y1 - y0 > 1); }
  };
  struct Key {
    std::uint16_t x, y;
    std::uint32_t rank;
  };

  void PrepareGrid(int width, int height, int target);
  // The tree from the cell pyramid alone; false when it would need to go below the binned depth.
  bool RunBinned(int target);
  // The node-by-node tree (same result), for what RunBinned declines.
  void RunGeneral(const FastCandidate* candidates, int count, int min_x, int min_y, int target);
  // Moves every candidate into buffer_[0] in binned-cell order (once per RunGeneral, when a binned cell must split).
  void ScatterKeys(const FastCandidate* candidates, int count, int min_x, int min_y);
  void Split(int id, std::vector<int>* out);
  // From winners_: the `keep` best (all if keep < 0), as increasing candidate indices.
  void Select(int count, int keep, std::vector<int>* selected);

  CellGrid grid_;
  // Keys order by score, then earlier row-major index: rank = score * 2^24 + 2^24 - 1 - index (0: no candidate).
  std::vector<std::int32_t> count_;  // per pyramid cell
  std::vector<std::uint32_t> best_;  // per pyramid cell: largest rank
  std::vector<std::int32_t> ids_, next_ids_, by_count_, split_order_;
  std::vector<std::uint8_t> split_;
  std::vector<std::uint32_t> winners_;  // best rank of each final node
  std::vector<std::uint8_t> flag_;      // per candidate: 1 kept, 2 tied at the keep cut
  // General tree only.
  std::vector<std::int32_t> cell_start_, cell_fill_;  // binned-cell prefix sums, scatter cursors
  std::vector<Node> nodes_;
  std::vector<Key> buffer_[2];  // a split below the binned depth moves keys from one to the other
  std::vector<int> alive_, next_;
  std::vector<char> dead_;
  std::vector<std::pair<int, int>> order_;  // (-count, id) of the nodes to split one at a time
};

}  // namespace attslam::kernels::orb
