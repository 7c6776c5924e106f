// The quadtree distribution: how many it keeps, that it covers the image, and that each region keeps its best.
#include "kernels/orb/orb_distribute.h"

#include <gtest/gtest.h>

#include <algorithm>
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
