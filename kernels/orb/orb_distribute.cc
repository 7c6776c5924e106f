#include "kernels/orb/orb_distribute.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "kernels/common/status.h"

namespace attslam::kernels::orb {
namespace {

// Deepest binned level, and the most cells it may hold (64 columns x 4^6 would be 2^18).
constexpr int kMaxDepth = 6;
constexpr int kMaxCells = 1 << 14;
constexpr std::uint32_t kIndexMask = (1u << 24) - 1;

std::uint32_t Rank(std::uint8_t score, int index) {
  return (std::uint32_t{score} << 24) | (kIndexMask - static_cast<std::uint32_t>(index));
}
int IndexOf(std::uint32_t rank) {
  return static_cast<int>(kIndexMask - (rank & kIndexMask));
}

// Bits of i spread to the even bit positions (x) of a cell number; y takes the odd ones, so the two bits a split
// decides form one base-4 digit, most significant first: quadrant q = right + 2 * bottom, the order Split uses.
std::uint32_t SpreadBits(std::uint32_t i) {
  std::uint32_t out = 0;
  for (int b = 0; b < 16; ++b) out |= ((i >> b) & 1u) << (2 * b);
  return out;
}

// Gives every coordinate of [a, b) its interval index at `depth` by the tree's own halving (the first half gets
// ceil(n / 2), as Split), so node bounds and cells agree exactly.
void FillAxis(int a, int b, int level, int depth, std::uint32_t index, std::uint32_t base, int shift,
              std::uint32_t* code) {
  if (a >= b) return;
  if (level == depth) {
    const std::uint32_t c = base + (SpreadBits(index) << shift);
    for (int v = a; v < b; ++v) code[v] = c;
    return;
  }
  const int mid = a + (b - a + 1) / 2;
  FillAxis(a, mid, level + 1, depth, 2 * index, base, shift, code);
  FillAxis(mid, b, level + 1, depth, 2 * index + 1, base, shift, code);
}

// unit[offset[d] + z] for the cell z of depth d with bounds [x0, x1) x [y0, y1), and its descendants.
void FillUnit(int x0, int y0, int x1, int y1, int d, int depth, int z, const std::int32_t* offset, std::uint8_t* unit) {
  unit[offset[d] + z] = (x1 - x0 <= 1 && y1 - y0 <= 1) ? 1 : 0;
  if (d == depth) return;
  const int mx = x0 + (x1 - x0 + 1) / 2, my = y0 + (y1 - y0 + 1) / 2;
  FillUnit(x0, y0, mx, my, d + 1, depth, 4 * z, offset, unit);
  FillUnit(mx, y0, x1, my, d + 1, depth, 4 * z + 1, offset, unit);
  FillUnit(x0, my, mx, y1, d + 1, depth, 4 * z + 2, offset, unit);
  FillUnit(mx, my, x1, y1, d + 1, depth, 4 * z + 3, offset, unit);
}

}  // namespace

void QuadtreeDistributor::PrepareGrid(int width, int height, int target) {
  // Initial nodes: round(width / height) columns of full height (capped at 64; only absurdly wide images reach it).
  const int columns = std::clamp(static_cast<int>(std::lround(static_cast<double>(width) / height)), 1, 64);
  // One level below where a uniform spread would reach the target, so the one-at-a-time round usually has the
  // children's counts at hand.
  int depth = 0;
  while (depth < kMaxDepth && (columns << (2 * depth)) < target) ++depth;
  depth = std::min(depth + 1, kMaxDepth);
  while (depth > 0 && (columns << (2 * depth)) > kMaxCells) --depth;
  if (grid_.width == width && grid_.height == height && grid_.columns == columns && grid_.depth == depth) return;
  CellGrid& g = grid_;
  g.width = width;
  g.height = height;
  g.columns = columns;
  g.depth = depth;
  g.column_bound.resize(static_cast<std::size_t>(columns) + 1);
  for (int c = 0; c <= columns; ++c) {
    g.column_bound[static_cast<std::size_t>(c)] = static_cast<int>(static_cast<long long>(width) * c / columns);
  }
  g.offset.assign(static_cast<std::size_t>(depth) + 2, 0);
  for (int d = 0; d <= depth; ++d)
    g.offset[static_cast<std::size_t>(d) + 1] = g.offset[static_cast<std::size_t>(d)] + g.cells(d);
  g.x_code.assign(static_cast<std::size_t>(width), 0);
  g.y_code.assign(static_cast<std::size_t>(height), 0);
  g.unit.assign(static_cast<std::size_t>(g.offset.back()), 0);
  const std::uint32_t binned = static_cast<std::uint32_t>(g.offset[static_cast<std::size_t>(depth)]);
  for (int c = 0; c < columns; ++c) {
    const int x0 = g.column_bound[static_cast<std::size_t>(c)], x1 = g.column_bound[static_cast<std::size_t>(c) + 1];
    FillAxis(x0, x1, 0, depth, 0, binned + (static_cast<std::uint32_t>(c) << (2 * depth)), 0, g.x_code.data());
    FillUnit(x0, 0, x1, height, 0, depth, c, g.offset.data(), g.unit.data());
  }
  FillAxis(0, height, 0, depth, 0, 0, 1, g.y_code.data());
  // What RunBinned sizes per call is bounded by the cells of the binned depth (it descends only above it).
  const std::size_t cells = static_cast<std::size_t>(g.cells(depth));
  ids_.reserve(cells + 1);
  next_ids_.reserve(cells + 1);
  split_order_.reserve(cells);
  split_.reserve(cells);
  winners_.reserve(4 * cells + 1);
  count_.reserve(static_cast<std::size_t>(g.offset.back()));
  best_.reserve(static_cast<std::size_t>(g.offset.back()));
  cell_start_.reserve(cells + 1);
  cell_fill_.reserve(cells);
}

void QuadtreeDistributor::Reserve(int candidates) {
  const std::size_t n = static_cast<std::size_t>(std::max(candidates, 0));
  flag_.reserve(n);
  by_count_.reserve(n + 2);  // counts of one cell are at most the candidates
  buffer_[0].reserve(n);
  buffer_[1].reserve(n);
}

bool QuadtreeDistributor::RunBinned(int target) {
  const CellGrid& g = grid_;
  auto at = [&](int d) { return static_cast<std::size_t>(g.offset[static_cast<std::size_t>(d)]); };
  auto expandable = [&](std::size_t cell) { return (count_[cell] > 1) & (g.unit[cell] ^ 1); };
  // After every complete round the nodes are exactly the non-empty cells of the current depth d (a node that stopped
  // splitting holds one candidate, or one pixel, and so fills exactly one cell of every depth below it). What the
  // rounds change is the nodes' creation order, which breaks ties in the one-at-a-time round: ids_ holds the
  // expandable cells of depth d in that order (cell order while only full rounds have run).
  int d = 0;
  ids_.resize(static_cast<std::size_t>(g.cells(0)) + 1);
  int n_ids = 0;
  for (int z = 0; z < g.cells(0); ++z) {
    ids_[static_cast<std::size_t>(n_ids)] = z;
    n_ids += expandable(static_cast<std::size_t>(z));
  }
  // The expandable children of `parents`, in the parents' order: the creation order of the next depth.
  auto descend = [&](const std::int32_t* parents, int n_parents) {
    next_ids_.resize(4 * static_cast<std::size_t>(n_parents) + 1);
    const std::size_t child_base = at(d + 1);
    int n = 0;
    for (int k = 0; k < n_parents; ++k) {
      for (int q = 0; q < 4; ++q) {
        const int child = 4 * parents[k] + q;
        next_ids_[static_cast<std::size_t>(n)] = child;
        n += expandable(child_base + static_cast<std::size_t>(child));
      }
    }
    ids_.swap(next_ids_);
    n_ids = n;
    ++d;
  };
  bool partial = false;
  for (;;) {
    const std::int32_t* count = count_.data() + at(d);
    const int cells = g.cells(d);
    int alive = 0;
    for (int z = 0; z < cells; ++z) alive += count[z] > 0;
    if (alive >= target || n_ids == 0) break;
    if (d == g.depth) return false;     // the next round needs cells below the binned depth
    if (alive + 3 * n_ids <= target) {  // a full round: every expandable node splits
      descend(ids_.data(), n_ids);
      continue;
    }
    // One at a time, the most populated first, ties in creation order: a stable counting sort by count, descending.
    int most = 0;
    for (int k = 0; k < n_ids; ++k) most = std::max(most, count[ids_[static_cast<std::size_t>(k)]]);
    by_count_.assign(static_cast<std::size_t>(most) + 1, 0);
    for (int k = 0; k < n_ids; ++k)
      ++by_count_[static_cast<std::size_t>(most - count[ids_[static_cast<std::size_t>(k)]])];
    int sum = 0;
    for (int& b : by_count_) sum += std::exchange(b, sum);
    split_order_.resize(static_cast<std::size_t>(n_ids));
    for (int k = 0; k < n_ids; ++k) {
      const int z = ids_[static_cast<std::size_t>(k)];
      split_order_[static_cast<std::size_t>(by_count_[static_cast<std::size_t>(most - count[z])]++)] = z;
    }
    split_.assign(static_cast<std::size_t>(cells), 0);
    const std::int32_t* children = count_.data() + at(d + 1);
    int n_split = 0;
    while (n_split < n_ids && alive < target) {
      const int z = split_order_[static_cast<std::size_t>(n_split++)];
      const std::int32_t* ch = children + 4 * z;
      alive += (ch[0] > 0) + (ch[1] > 0) + (ch[2] > 0) + (ch[3] > 0) - 1;
      split_[static_cast<std::size_t>(z)] = 1;
    }
    if (alive >= target) {
      partial = true;
      break;
    }
    // Every expandable node split and still short: a complete round whose children were made in split order.
    descend(split_order_.data(), n_split);
  }
  // Winners: a non-empty cell of depth d, or the non-empty children of one split in a partial round.
  const std::int32_t* count = count_.data() + at(d);
  const std::uint32_t* best = best_.data() + at(d);
  const int cells = g.cells(d);
  winners_.resize(4 * static_cast<std::size_t>(cells) + 1);
  std::uint32_t* w = winners_.data();
  int n = 0;
  if (!partial) {
    for (int z = 0; z < cells; ++z) {
      w[n] = best[z];
      n += count[z] > 0;
    }
  } else {
    const std::int32_t* ccount = count_.data() + at(d + 1);
    const std::uint32_t* cbest = best_.data() + at(d + 1);
    for (int z = 0; z < cells; ++z) {
      const int s = split_[static_cast<std::size_t>(z)];
      w[n] = best[z];
      n += (count[z] > 0) & (s ^ 1);
      for (int q = 0; q < 4; ++q) {
        w[n] = cbest[4 * z + q];
        n += s & (ccount[4 * z + q] > 0);
      }
    }
  }
  winners_.resize(static_cast<std::size_t>(n));
  return true;
}

void QuadtreeDistributor::ScatterKeys(const FastCandidate* candidates, int count, int min_x, int min_y) {
  const std::int32_t binned = grid_.offset[static_cast<std::size_t>(grid_.depth)];
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  Key* keys = buffer_[0].data();
  for (int i = 0; i < count; ++i) {
    const FastCandidate& c = candidates[i];
    const int x = c.x - min_x, y = c.y - min_y;
    const std::uint32_t cell = grid_.x_code[static_cast<std::size_t>(x)] + grid_.y_code[static_cast<std::size_t>(y)];
    keys[cell_fill_[cell - static_cast<std::uint32_t>(binned)]++] = {static_cast<std::uint16_t>(x),
                                                                     static_cast<std::uint16_t>(y), Rank(c.score, i)};
  }
}

void QuadtreeDistributor::Split(int id, std::vector<int>* out) {
  const Node parent = nodes_[static_cast<std::size_t>(id)];  // a copy: push_back below may move nodes_
  const int half_x = (parent.x1 - parent.x0 + 1) / 2;        // ceil of half, as ORB-SLAM
  const int half_y = (parent.y1 - parent.y0 + 1) / 2;
  const int mid_x = parent.x0 + half_x, mid_y = parent.y0 + half_y;
  const int bx[3] = {parent.x0, mid_x, parent.x1}, by[3] = {parent.y0, mid_y, parent.y1};
  auto add = [&](int q, int begin, int end, int buffer, int cell0, int cell1) {
    if (begin == end) return;
    const int qx = q & 1, qy = q >> 1;
    nodes_.push_back({bx[qx], by[qy], bx[qx + 1], by[qy + 1], begin, end, buffer, cell0, cell1});
    dead_.push_back(0);
    out->push_back(static_cast<int>(nodes_.size()) - 1);
  };
  const int span = parent.cell1 - parent.cell0;
  if (parent.cell0 >= 0 && span > 1) {
    // Above the binned depth: quadrant q is the q-th quarter of the node's cells, already counted.
    const int quarter = span / 4;
    for (int q = 0; q < 4; ++q) {
      const int c0 = parent.cell0 + q * quarter, c1 = c0 + quarter;
      add(q, cell_start_[static_cast<std::size_t>(c0)], cell_start_[static_cast<std::size_t>(c1)], 0, c0, c1);
    }
    return;
  }
  // Below it: partition the node's keys into the other buffer. Quadrant counts from three sums, then a scatter whose
  // four cursors live in registers (selected with masks: the quadrant of the next key is unpredictable).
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
  int begin = parent.begin;
  for (int q = 0; q < 4; ++q) {
    add(q, begin, begin + counts[q], 1 - parent.buffer, -1, -1);
    begin += counts[q];
  }
}

void QuadtreeDistributor::RunGeneral(const FastCandidate* candidates, int count, int min_x, int min_y, int target) {
  const CellGrid& g = grid_;
  const int binned = g.offset[static_cast<std::size_t>(g.depth)], cells = g.cells(g.depth);
  cell_start_.resize(static_cast<std::size_t>(cells) + 1);
  cell_start_[0] = 0;
  for (int c = 0; c < cells; ++c) {
    cell_start_[static_cast<std::size_t>(c) + 1] =
        cell_start_[static_cast<std::size_t>(c)] + count_[static_cast<std::size_t>(binned + c)];
  }
  nodes_.clear();
  dead_.clear();
  alive_.clear();
  buffer_[0].resize(static_cast<std::size_t>(count));
  buffer_[1].resize(static_cast<std::size_t>(count));
  const int per_column = 1 << (2 * g.depth);
  for (int col = 0; col < g.columns; ++col) {
    const int c0 = col * per_column, c1 = c0 + per_column;
    const int begin = cell_start_[static_cast<std::size_t>(c0)], end = cell_start_[static_cast<std::size_t>(c1)];
    if (begin == end) continue;
    nodes_.push_back({g.column_bound[static_cast<std::size_t>(col)], 0,
                      g.column_bound[static_cast<std::size_t>(col) + 1], g.height, begin, end, 0, c0, c1});
    dead_.push_back(0);
    alive_.push_back(static_cast<int>(nodes_.size()) - 1);
  }
  // Splitting a node at the binned depth needs its keys: move them all into cell order, once.
  bool scattered = false;
  auto split = [&](int id, std::vector<int>* out) {
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    if (!scattered && n.cell0 >= 0 && n.cell1 - n.cell0 == 1) {
      ScatterKeys(candidates, count, min_x, min_y);
      scattered = true;
    }
    Split(id, out);
  };

  while (static_cast<int>(alive_.size()) < target) {
    int expandable = 0;
    for (int id : alive_) expandable += nodes_[static_cast<std::size_t>(id)].Expandable() ? 1 : 0;
    if (expandable == 0) break;
    next_.clear();
    if (static_cast<int>(alive_.size()) + 3 * expandable <= target) {
      // A full round cannot overshoot: split every expandable node.
      for (int id : alive_) {
        if (nodes_[static_cast<std::size_t>(id)].Expandable()) {
          split(id, &next_);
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
      split(id, &next_);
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
  const std::uint32_t* cell_best = best_.data() + binned;
  for (int id : alive_) {
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    std::uint32_t best = 0;
    if (n.cell0 >= 0) {
      for (int c = n.cell0; c < n.cell1; ++c) best = std::max(best, cell_best[c]);
    } else {
      const Key* keys = buffer_[n.buffer].data();
      for (int i = n.begin; i < n.end; ++i) best = std::max(best, keys[i].rank);
    }
    winners_.push_back(best);
  }
}

void QuadtreeDistributor::Select(int count, int keep, std::vector<int>* selected) {
  // Flag the winners, then read the flags in index order: the output comes out increasing without a sort.
  flag_.assign(static_cast<std::size_t>(count), 0);
  const int n_winners = static_cast<int>(winners_.size());
  int kept = n_winners, tied_quota = 0;
  if (keep >= 0 && n_winners > keep) {
    // The `keep` largest ranks: every winner scoring above the cut score s, and the tied ones at s with the lowest
    // indices (rank order within a score), which the index-order pass below meets first.
    int per_score[256] = {};
    for (std::uint32_t r : winners_) ++per_score[r >> 24];
    int above = 0, s = 255;
    while (above + per_score[s] < keep) above += per_score[s--];
    tied_quota = keep - above;
    for (std::uint32_t r : winners_) {
      const int score = static_cast<int>(r >> 24);
      flag_[static_cast<std::size_t>(IndexOf(r))] = static_cast<std::uint8_t>((score > s) | ((score == s) << 1));
    }
    kept = keep;
  } else {
    for (std::uint32_t r : winners_) flag_[static_cast<std::size_t>(IndexOf(r))] = 1;
  }
  selected->resize(static_cast<std::size_t>(kept) + 1);
  int* out = selected->data();
  int n = 0;
  for (int i = 0; i < count; ++i) {
    const int f = flag_[static_cast<std::size_t>(i)];
    const int tied = (f >> 1) & (tied_quota > 0);
    out[n] = i;
    n += (f & 1) | tied;
    tied_quota -= tied;
  }
  ATTSLAM_CHECK(n == kept);
  selected->resize(static_cast<std::size_t>(kept));
}

void QuadtreeDistributor::Distribute(const FastCandidate* candidates, int count, int min_x, int min_y, int max_x,
                                     int max_y, int target, std::vector<int>* selected, int keep) {
  selected->clear();
  if (count <= 0 || target <= 0) return;
  ATTSLAM_CHECK(max_x > min_x && max_y > min_y && count < (1 << 24));
  const int width = max_x - min_x, height = max_y - min_y;
  PrepareGrid(width, height, target);
  const CellGrid& g = grid_;

  // One pass: count and best rank per binned cell; then sums and maxima up the pyramid.
  const std::size_t total_cells = static_cast<std::size_t>(g.offset.back());
  count_.resize(total_cells);
  best_.resize(total_cells);
  const std::size_t binned = static_cast<std::size_t>(g.offset[static_cast<std::size_t>(g.depth)]);
  std::fill(count_.begin() + static_cast<std::ptrdiff_t>(binned), count_.end(), 0);
  std::fill(best_.begin() + static_cast<std::ptrdiff_t>(binned), best_.end(), 0u);
  for (int i = 0; i < count; ++i) {
    const FastCandidate& c = candidates[i];
    const int x = c.x - min_x, y = c.y - min_y;
    ATTSLAM_CHECK(x >= 0 && x < width && y >= 0 && y < height);
    const std::uint32_t cell = g.x_code[static_cast<std::size_t>(x)] + g.y_code[static_cast<std::size_t>(y)];
    ++count_[cell];
    best_[cell] = std::max(best_[cell], Rank(c.score, i));
  }
  for (int d = g.depth - 1; d >= 0; --d) {
    std::int32_t* cnt = count_.data() + g.offset[static_cast<std::size_t>(d)];
    std::uint32_t* bst = best_.data() + g.offset[static_cast<std::size_t>(d)];
    const std::int32_t* ccnt = count_.data() + g.offset[static_cast<std::size_t>(d) + 1];
    const std::uint32_t* cbst = best_.data() + g.offset[static_cast<std::size_t>(d) + 1];
    for (int z = 0; z < g.cells(d); ++z) {
      cnt[z] = ccnt[4 * z] + ccnt[4 * z + 1] + ccnt[4 * z + 2] + ccnt[4 * z + 3];
      bst[z] = std::max(std::max(cbst[4 * z], cbst[4 * z + 1]), std::max(cbst[4 * z + 2], cbst[4 * z + 3]));
    }
  }
  if (!RunBinned(target)) RunGeneral(candidates, count, min_x, min_y, target);
  Select(count, keep, selected);
}

}  // namespace attslam::kernels::orb
