// Spatial distribution of FAST candidates: ORB-SLAM's quadtree, which keeps the strongest corner per region.
//
// The region is split into ~square initial nodes, then every node holding more than one candidate is split into
// four (halves rounded up), until there are at least `target` nodes or no node can be split. When a full round of
// splits would overshoot the target, nodes are split one at a time, the most populated first, stopping as soon as
// the target is reached (so a level may end up to 3 nodes over it, as in ORB-SLAM). Each node then keeps its
// candidate of highest score, the earliest in row-major order on ties; when more than `keep` nodes remain, only the
// `keep` strongest of those winners (same order) are kept. Pure scalar code: every ISA shares it.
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

 private:
  struct Node {
    int x0, y0, x1, y1;  // half-open bounds relative to (min_x, min_y)
    int begin, end;      // range of buffer_[buffer]
    int buffer;          // which of the two key buffers holds the node's keys
    int count() const { return end - begin; }
    bool Expandable() const { return count() > 1 && (x1 - x0 > 1 || y1 - y0 > 1); }
  };
  // A candidate as the tree sees it: position relative to the region, and a key that orders by score and then
  // by earlier row-major index (rank = score * 2^24 + 2^24 - 1 - index), so the best of a node is its largest key.
  struct Key {
    std::uint16_t x, y;
    std::uint32_t rank;
  };
  // Replaces node `id` by its non-empty children, appended to *out.
  void Split(int id, std::vector<int>* out);

  std::vector<Node> nodes_;
  std::vector<Key> buffer_[2];        // a split moves a node's keys from one to the other
  std::vector<std::uint8_t> column_;  // initial column of each candidate
  std::vector<int> alive_, next_;
  std::vector<char> dead_;
  std::vector<std::pair<int, int>> order_;  // (-count, id) of the nodes to split one at a time
  std::vector<std::uint32_t> winners_;      // best key of each final node
};

}  // namespace attslam::kernels::orb
