// The quadtree distribution: how many it keeps, that it covers the image, and that each region keeps its best.
#include "kernels/orb/orb_distribute.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

namespace attslam::kernels::orb {
namespace {

std::vector<FastCandidate> RandomCandidates(int n, int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  std::set<std::pair<int, int>> used;
  std::vector<FastCandidate> c;
  while (static_cast<int>(c.size()) < n) {
    const int x = static_cast<int>(rng() % static_cast<unsigned>(width)),
              y = static_cast<int>(rng() % static_cast<unsigned>(height));
    if (!used.insert({y, x}).second) continue;
    c.push_back(
        {static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::uint8_t>(8 + rng() % 200)});
  }
  std::sort(c.begin(), c.end(),
            [](const FastCandidate& a, const FastCandidate& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  return c;
}

// ORB-SLAM's quadtree written plainly, every node holding its candidates' indices: the reference the binned
// distributor must equal exactly (same nodes, same split order and ties, same winners).
std::vector<int> ReferenceDistribute(const std::vector<FastCandidate>& cand, int min_x, int min_y, int max_x, int max_y,
                                     int target, int keep = -1) {
  struct RefNode {
    int x0, y0, x1, y1, id;
    std::vector<int> members;
  };
  if (cand.empty() || target <= 0) return {};
  const int width = max_x - min_x, height = max_y - min_y;
  const int columns = std::clamp(static_cast<int>(std::lround(static_cast<double>(width) / height)), 1, 64);
  int next_id = 0;
  std::vector<RefNode> alive;
  for (int c = 0; c < columns; ++c) {
    RefNode n{width * c / columns, 0, width * (c + 1) / columns, height, 0, {}};
    for (int i = 0; i < static_cast<int>(cand.size()); ++i) {
      const int x = cand[static_cast<std::size_t>(i)].x - min_x;
      if (x >= n.x0 && x < n.x1) n.members.push_back(i);
    }
    if (!n.members.empty()) {
      n.id = next_id++;
      alive.push_back(std::move(n));
    }
  }
  auto expandable = [](const RefNode& n) { return n.members.size() > 1 && (n.x1 - n.x0 > 1 || n.y1 - n.y0 > 1); };
  auto split = [&](const RefNode& n) {
    const int mx = n.x0 + (n.x1 - n.x0 + 1) / 2, my = n.y0 + (n.y1 - n.y0 + 1) / 2;
    std::vector<RefNode> children;
    for (int q = 0; q < 4; ++q) {
      RefNode c{q & 1 ? mx : n.x0, q >> 1 ? my : n.y0, q & 1 ? n.x1 : mx, q >> 1 ? n.y1 : my, 0, {}};
      for (int i : n.members) {
        const int x = cand[static_cast<std::size_t>(i)].x - min_x, y = cand[static_cast<std::size_t>(i)].y - min_y;
        if (x >= c.x0 && x < c.x1 && y >= c.y0 && y < c.y1) c.members.push_back(i);
      }
      if (!c.members.empty()) {
        c.id = next_id++;
        children.push_back(std::move(c));
      }
    }
    return children;
  };
  while (static_cast<int>(alive.size()) < target) {
    const int n_expandable = static_cast<int>(std::count_if(alive.begin(), alive.end(), expandable));
    if (n_expandable == 0) break;
    std::vector<RefNode> next;
    if (static_cast<int>(alive.size()) + 3 * n_expandable <= target) {
      for (const RefNode& n : alive) {
        if (!expandable(n)) {
          next.push_back(n);
          continue;
        }
        for (RefNode& c : split(n)) next.push_back(std::move(c));
      }
      alive = std::move(next);
      continue;
    }
    std::vector<const RefNode*> order;
    for (const RefNode& n : alive) {
      if (expandable(n)) order.push_back(&n);
    }
    std::sort(order.begin(), order.end(), [](const RefNode* a, const RefNode* b) {
      return a->members.size() != b->members.size() ? a->members.size() > b->members.size() : a->id < b->id;
    });
    std::set<int> dead;
    int alive_count = static_cast<int>(alive.size());
    for (const RefNode* n : order) {
      std::vector<RefNode> children = split(*n);
      dead.insert(n->id);
      alive_count += static_cast<int>(children.size()) - 1;
      for (RefNode& c : children) next.push_back(std::move(c));
      if (alive_count >= target) break;
    }
    std::vector<RefNode> survivors;
    for (const RefNode& n : alive) {
      if (!dead.count(n.id)) survivors.push_back(n);
    }
    for (RefNode& c : next) survivors.push_back(std::move(c));
    alive = std::move(survivors);
  }
  // Best of a node: highest score, then lowest index; the kept winners are ranked the same way.
  auto better = [&](int a, int b) {
    const int sa = cand[static_cast<std::size_t>(a)].score, sb = cand[static_cast<std::size_t>(b)].score;
    return sa != sb ? sa > sb : a < b;
  };
  std::vector<int> winners;
  for (const RefNode& n : alive) winners.push_back(*std::min_element(n.members.begin(), n.members.end(), better));
  if (keep >= 0 && static_cast<int>(winners.size()) > keep) {
    std::sort(winners.begin(), winners.end(), better);
    winners.resize(static_cast<std::size_t>(keep));
  }
  std::sort(winners.begin(), winners.end());
  return winners;
}

std::vector<FastCandidate> RowMajor(std::vector<FastCandidate> c) {
  std::stable_sort(c.begin(), c.end(),
                   [](const FastCandidate& a, const FastCandidate& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  return c;
}

TEST(Quadtree, EmptyInputOrTargetSelectsNothing) {
  QuadtreeDistributor d;
  std::vector<int> sel = {1, 2};
  d.Distribute(nullptr, 0, 0, 0, 100, 100, 10, &sel);
  EXPECT_TRUE(sel.empty());
  const auto c = RandomCandidates(10, 100, 100, 1);
  d.Distribute(c.data(), 10, 0, 0, 100, 100, 0, &sel);
  EXPECT_TRUE(sel.empty());
}

TEST(Quadtree, KeepsEverythingWhenThereAreFewerCandidatesThanTheTarget) {
  QuadtreeDistributor d;
  const auto c = RandomCandidates(37, 200, 120, 2);
  std::vector<int> sel;
  d.Distribute(c.data(), 37, 0, 0, 200, 120, 100, &sel);
  ASSERT_EQ(sel.size(), 37u);
  for (int i = 0; i < 37; ++i) EXPECT_EQ(sel[static_cast<std::size_t>(i)], i);
}

TEST(Quadtree, ReachesTheTargetAndOvershootsByAtMostThree) {
  QuadtreeDistributor d;
  for (int target : {1, 2, 5, 17, 100, 217, 500}) {
    for (unsigned seed = 0; seed < 4; ++seed) {
      const auto c = RandomCandidates(3000, 714, 442, seed);
      std::vector<int> sel;
      d.Distribute(c.data(), 3000, 0, 0, 714, 442, target, &sel);
      EXPECT_GE(static_cast<int>(sel.size()), target) << target;
      EXPECT_LE(static_cast<int>(sel.size()), std::max(target + 3, 4)) << target;
      EXPECT_TRUE(std::is_sorted(sel.begin(), sel.end()));
      EXPECT_EQ(std::set<int>(sel.begin(), sel.end()).size(), sel.size());
    }
  }
}

TEST(Quadtree, CoversSparseRegionsInsteadOfTakingTheStrongestCluster) {
  // 2000 strong corners packed in the top-left 60x60, and 8 weak isolated ones spread elsewhere: a plain
  // strongest-N selection would take only the cluster; the quadtree keeps every isolated one.
  std::vector<FastCandidate> c;
  for (int y = 20; y < 80; y += 2) {
    for (int x = 20; x < 80; x += 2) c.push_back({static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), 250});
  }
  const int lone[8][2] = {{400, 30}, {600, 60}, {300, 300}, {700, 400}, {100, 420}, {500, 200}, {200, 200}, {650, 250}};
  for (const auto& p : lone) c.push_back({static_cast<std::uint16_t>(p[0]), static_cast<std::uint16_t>(p[1]), 9});
  std::sort(c.begin(), c.end(),
            [](const FastCandidate& a, const FastCandidate& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  QuadtreeDistributor d;
  std::vector<int> sel;
  d.Distribute(c.data(), static_cast<int>(c.size()), 16, 16, 736, 464, 50, &sel);
  int weak = 0;
  for (int i : sel) weak += c[static_cast<std::size_t>(i)].score == 9 ? 1 : 0;
  EXPECT_EQ(weak, 8);
}

TEST(Quadtree, EachRegionKeepsItsStrongestCandidate) {
  // Four well separated clusters of 50, each with one outstanding score: with a target of 4 each cluster becomes
  // one node and keeps its best.
  std::vector<FastCandidate> c;
  const int centres[4][2] = {{100, 100}, {500, 100}, {100, 350}, {500, 350}};
  std::mt19937 rng(5);
  for (const auto& ctr : centres) {
    for (int i = 0; i < 50; ++i) {
      c.push_back({static_cast<std::uint16_t>(ctr[0] + i % 10), static_cast<std::uint16_t>(ctr[1] + i / 10),
                   static_cast<std::uint8_t>(i == 23 ? 200 : 10 + rng() % 100)});
    }
  }
  std::sort(c.begin(), c.end(),
            [](const FastCandidate& a, const FastCandidate& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  QuadtreeDistributor d;
  std::vector<int> sel;
  d.Distribute(c.data(), static_cast<int>(c.size()), 0, 0, 720, 480, 4, &sel);
  ASSERT_EQ(sel.size(), 4u);
  for (int i : sel) EXPECT_EQ(c[static_cast<std::size_t>(i)].score, 200);
}

TEST(Quadtree, KeepKeepsTheStrongestRegionWinners) {
  // Split into 2N regions, keep N: exactly the N strongest of the 2N winners (ties: earlier index first).
  QuadtreeDistributor d;
  for (unsigned seed = 0; seed < 4; ++seed) {
    const auto c = RandomCandidates(3000, 714, 442, seed);
    std::vector<int> all, kept;
    d.Distribute(c.data(), 3000, 0, 0, 714, 442, 434, &all);
    d.Distribute(c.data(), 3000, 0, 0, 714, 442, 434, &kept, 217);
    ASSERT_GT(all.size(), 217u);
    std::vector<int> expected = all;
    std::stable_sort(expected.begin(), expected.end(), [&](int a, int b) {
      return c[static_cast<std::size_t>(a)].score > c[static_cast<std::size_t>(b)].score;
    });
    expected.resize(217);
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(kept, expected) << seed;
  }
  // keep at or above the node count changes nothing.
  const auto c = RandomCandidates(500, 300, 200, 7);
  std::vector<int> a, b;
  d.Distribute(c.data(), 500, 0, 0, 300, 200, 50, &a);
  d.Distribute(c.data(), 500, 0, 0, 300, 200, 50, &b, 1000);
  EXPECT_EQ(a, b);
}

TEST(Quadtree, IsDeterministicAndReusable) {
  QuadtreeDistributor d;
  const auto big = RandomCandidates(5000, 714, 442, 9), small = RandomCandidates(300, 100, 80, 10);
  std::vector<int> a, b, s1, s2;
  d.Distribute(big.data(), 5000, 0, 0, 714, 442, 217, &a);
  d.Distribute(small.data(), 300, 0, 0, 100, 80, 60, &s1);
  d.Distribute(big.data(), 5000, 0, 0, 714, 442, 217, &b);
  QuadtreeDistributor fresh;
  fresh.Distribute(small.data(), 300, 0, 0, 100, 80, 60, &s2);
  EXPECT_EQ(a, b);
  EXPECT_EQ(s1, s2);
}

}  // namespace
}  // namespace attslam::kernels::orb

namespace attslam::kernels::orb {
namespace {

// The binned tree equals the plain one on uniform, clustered and duplicated candidates, over region sizes from a
// few pixels to wider than the pyramid's base, every target from 1 to past the candidate count, with and without
// `keep`. One distributor serves every case, so stale tables from an earlier size would show too.
TEST(Quadtree, EqualsThePlainQuadtree) {
  std::mt19937 rng(11);
  QuadtreeDistributor d;
  int cases = 0;
  const int sizes[][2] = {{714, 442}, {154, 78}, {5, 3}, {1, 40}, {40, 1}, {1300, 200}, {300, 310}, {61, 17}};
  for (const auto& size : sizes) {
    const int w = size[0], h = size[1];
    for (int kind = 0; kind < 3; ++kind) {
      std::vector<FastCandidate> c;
      const int n = std::min(4000, w * h / 3 + 1);
      for (int i = 0; i < n; ++i) {
        int x = static_cast<int>(rng() % static_cast<unsigned>(w)),
            y = static_cast<int>(rng() % static_cast<unsigned>(h));
        if (kind == 1 && i % 4 != 0) {  // three quarters in a small cluster: splits go below the binned depth
          x = std::min(w - 1, x % std::max(1, w / 16) + w / 3);
          y = std::min(h - 1, y % std::max(1, h / 16) + h / 2);
        }
        if (kind == 2 && i % 5 == 0 && !c.empty()) {  // repeated positions: 1x1 nodes that cannot split
          x = c.back().x - 7;
          y = c.back().y - 7;
        }
        // Few score levels, so ties between equal scores decide many nodes.
        c.push_back({static_cast<std::uint16_t>(x + 7), static_cast<std::uint16_t>(y + 7),
                     static_cast<std::uint8_t>(8 + rng() % 6)});
      }
      c = RowMajor(std::move(c));
      for (int target : {1, 2, 3, 4, 5, 9, 17, 46, 93, 100, 217, 434, 1000, 5000}) {
        for (int keep : {-1, target / 2}) {
          std::vector<int> got;
          d.Distribute(c.data(), static_cast<int>(c.size()), 7, 7, w + 7, h + 7, target, &got, keep);
          ASSERT_EQ(got, ReferenceDistribute(c, 7, 7, w + 7, h + 7, target, keep))
              << w << "x" << h << " kind " << kind << " target " << target << " keep " << keep;
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, 8 * 3 * 14 * 2);
}

}  // namespace
}  // namespace attslam::kernels::orb
