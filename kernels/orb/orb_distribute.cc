#include "kernels/orb/orb_distribute.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "kernels/common/status.h"

namespace attslam::kernels::orb {

void QuadtreeDistributor::Split(int id, std::vector<int>* out) {
  const Node parent = nodes_[static_cast<std::size_t>(id)];  // a copy: push_back below may move nodes_
  const int half_x = (parent.x1 - parent.x0 + 1) / 2;        // ceil of half, as ORB-SLAM
  const int half_y = (parent.y1 - parent.y0 + 1) / 2;
  const int mid_x = parent.x0 + half_x, mid_y = parent.y0 + half_y;
  // Quadrant counts from three sums, then a scatter whose four cursors live in registers: a histogram in memory
  // would chain every key through a store-to-load dependency.
  int right = 0, bottom = 0, both = 0;
  const Key* in = buffer_[parent.buffer].data();
  Key* out_keys = buffer_[1 - parent.buffer].data();
  for (int i = parent.begin; i < parent.end; ++i) {
    const Key& k = in[i];
    const int r = k.x >= mid_x, b = k.y >= mid_y;
    right += r;
    bottom += b;
    both += r & b;
  }
  const int n = parent.end - parent.begin;
  const int counts[4] = {n - right - bottom + both, right - both, bottom - both, both};
  int p0 = parent.begin, p1 = p0 + counts[0], p2 = p1 + counts[1], p3 = p2 + counts[2];
  // The cursor is selected with masks, not a ?: chain (which compiles to branches, and the quadrant of the next key
  // is unpredictable).
  for (int i = parent.begin; i < parent.end; ++i) {
    const Key k = in[i];
    const int r = k.x >= mid_x, b = k.y >= mid_y;
    const int m0 = -((r | b) ^ 1), m1 = -(r & (b ^ 1)), m2 = -((r ^ 1) & b), m3 = -(r & b);
    out_keys[(p0 & m0) | (p1 & m1) | (p2 & m2) | (p3 & m3)] = k;
    p0 -= m0;
    p1 -= m1;
    p2 -= m2;
    p3 -= m3;
  }
  const int bx[3] = {parent.x0, mid_x, parent.x1}, by[3] = {parent.y0, mid_y, parent.y1};
  int begin = parent.begin;
  for (int q = 0; q < 4; ++q) {
    if (counts[q] == 0) continue;
    const int qx = q & 1, qy = q >> 1;
    nodes_.push_back({bx[qx], by[qy], bx[qx + 1], by[qy + 1], begin, begin + counts[q], 1 - parent.buffer});
    dead_.push_back(0);
    out->push_back(static_cast<int>(nodes_.size()) - 1);
    begin += counts[q];
  }
}

void QuadtreeDistributor::Distribute(const FastCandidate* candidates, int count, int min_x, int min_y, int max_x,
                                     int max_y, int target, std::vector<int>* selected, int keep) {
  selected->clear();
  if (count <= 0 || target <= 0) return;
  ATTSLAM_CHECK(max_x > min_x && max_y > min_y && count < (1 << 24));
  const int width = max_x - min_x, height = max_y - min_y;
  nodes_.clear();
  dead_.clear();
  alive_.clear();
  buffer_[0].resize(static_cast<std::size_t>(count));
  buffer_[1].resize(static_cast<std::size_t>(count));
  column_.resize(static_cast<std::size_t>(count));

  // Initial nodes: round(width / height) columns of full height (capped at 64 so the per-column tables stay on the
  // stack; only absurdly wide images reach the cap).
  const int columns = std::clamp(static_cast<int>(std::lround(static_cast<double>(width) / height)), 1, 64);
  int bound[65];
  for (int c = 0; c <= columns; ++c) bound[c] = static_cast<int>(static_cast<long long>(width) * c / columns);
  int per_column[64] = {};
  std::vector<std::uint8_t>& column_of = column_;
  for (int i = 0; i < count; ++i) {
    const FastCandidate& c = candidates[i];
    const int x = c.x - min_x, y = c.y - min_y;
    ATTSLAM_CHECK(x >= 0 && x < width && y >= 0 && y < height);
    int col = 0;  // a fixed-count sum rather than a search loop, whose exit mispredicts as x jumps back each row
    for (int b = 1; b < columns; ++b) col += x >= bound[b];
    column_of[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(col);
    ++per_column[col];
  }
  int start[65];
  start[0] = 0;
  for (int col = 0; col < columns; ++col) start[col + 1] = start[col] + per_column[col];
  int fill[64];
  std::copy(start, start + columns, fill);
  for (int i = 0; i < count; ++i) {
    const FastCandidate& c = candidates[i];
    const std::uint32_t rank = (std::uint32_t{c.score} << 24) | ((1u << 24) - 1 - static_cast<std::uint32_t>(i));
    buffer_[0][static_cast<std::size_t>(fill[column_of[static_cast<std::size_t>(i)]]++)] = {
        static_cast<std::uint16_t>(c.x - min_x), static_cast<std::uint16_t>(c.y - min_y), rank};
  }
  for (int col = 0; col < columns; ++col) {
    if (per_column[col] == 0) continue;
    nodes_.push_back({bound[col], 0, bound[col + 1], height, start[col], start[col + 1], 0});
    dead_.push_back(0);
    alive_.push_back(static_cast<int>(nodes_.size()) - 1);
  }

  while (static_cast<int>(alive_.size()) < target) {
    int expandable = 0;
    for (int id : alive_) expandable += nodes_[static_cast<std::size_t>(id)].Expandable() ? 1 : 0;
    if (expandable == 0) break;
    next_.clear();
    if (static_cast<int>(alive_.size()) + 3 * expandable <= target) {
      // A full round cannot overshoot: split every expandable node.
      for (int id : alive_) {
        if (nodes_[static_cast<std::size_t>(id)].Expandable()) {
          Split(id, &next_);
        } else {
          next_.push_back(id);
        }
      }
      alive_.swap(next_);
      continue;
    }
    // Close to the target: split the most populated nodes first, one at a time.
    order_.clear();
    for (int id : alive_) {
      const Node& n = nodes_[static_cast<std::size_t>(id)];
      if (n.Expandable()) order_.emplace_back(-n.count(), id);
    }
    std::sort(order_.begin(), order_.end());
    int alive_count = static_cast<int>(alive_.size());
    for (const auto& [neg_count, id] : order_) {
      const std::size_t before = next_.size();
      Split(id, &next_);
      dead_[static_cast<std::size_t>(id)] = 1;
      alive_count += static_cast<int>(next_.size() - before) - 1;
      if (alive_count >= target) break;
    }
    // Survivors keep their order, the new children follow.
    std::size_t kept = 0;
    for (int id : alive_) {
      if (!dead_[static_cast<std::size_t>(id)]) alive_[kept++] = id;
    }
    alive_.resize(kept);
    alive_.insert(alive_.end(), next_.begin(), next_.end());
  }

  winners_.clear();
  for (int id : alive_) {
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    std::uint32_t best = 0;
    const Key* keys = buffer_[n.buffer].data();
    for (int i = n.begin; i < n.end; ++i) best = std::max(best, keys[i].rank);
    winners_.push_back(best);
  }
  if (keep >= 0 && static_cast<int>(winners_.size()) > keep) {
    // Ranks are distinct (they embed the index), so this selection does not depend on the sort's tie order.
    std::nth_element(winners_.begin(), winners_.begin() + keep, winners_.end(), std::greater<>());
    winners_.resize(static_cast<std::size_t>(keep));
  }
  for (std::uint32_t best : winners_) selected->push_back(static_cast<int>((1u << 24) - 1 - (best & ((1u << 24) - 1))));
  std::sort(selected->begin(), selected->end());
}

}  // namespace attslam::kernels::orb
