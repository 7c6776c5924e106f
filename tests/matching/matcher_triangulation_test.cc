#include "runtime/matching/matcher.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "tests/matching/test_frames.h"

namespace attslam::matching {
namespace {

using namespace attslam::matching::test_frames;  // NOLINT(build/namespaces)

// ---------------------------------------------------------------------------------------------------------------
// SearchForTriangulation

Eigen::Matrix3d Intrinsics() {
  Eigen::Matrix3d K;
  K << 458.654, 0.0, 367.215, 0.0, 457.296, 248.375, 0.0, 0.0, 1.0;
  return K;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// F21 of camera 1 at the world origin and camera 2 at p_c2 = R21 p_w + t21: x2' K^-T [t21]x R21 K^-1 x1 = 0.
Eigen::Matrix3d Fundamental(const Eigen::Matrix3d& R21, const Eigen::Vector3d& t21) {
  const Eigen::Matrix3d Kinv = Intrinsics().inverse();
  return Kinv.transpose() * Skew(t21) * R21 * Kinv;
}

bool InBounds(const Eigen::Vector2d& x, double border) {
  return x.x() >= kBounds.min_x + border && x.x() <= kBounds.max_x - border && x.y() >= kBounds.min_y + border &&
         x.y() <= kBounds.max_y - border;
}

struct TriangulationScene {
  frontend::FrameFeatures f1, f2;
  Eigen::Matrix3d F21;
  std::vector<std::pair<int, int>> truth;  // usable true pairs
  std::set<int> decoys, unusable1, unusable2;
  std::vector<std::uint8_t> use1, use2;
};

// Points seen by a camera at the origin and one moved by 0.4 m sideways and rotated by 4 degrees; every tenth
// true pair is masked in f1, every tenth (offset 5) in f2; 25 f2 decoys carry f1's exact descriptor 25 px off the
// epipolar line.
TriangulationScene MakeTriangulationScene(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(20.0, 732.0), uy(20.0, 460.0), depth(2.0, 10.0), ang(0.0, 360.0),
      jitter(-2.0, 2.0), noise(-0.3, 0.3);
  std::uniform_int_distribution<int> flips(0, 6), level(0, 3);
  const Eigen::Matrix3d K = Intrinsics();
  const Eigen::Matrix3d R21 =
      Eigen::AngleAxisd(4.0 * std::numbers::pi / 180.0, Eigen::Vector3d(0.1, 1.0, 0.05).normalized())
          .toRotationMatrix();
  const Eigen::Vector3d t21 = -R21 * Eigen::Vector3d(0.4, 0.05, 0.05);
  TriangulationScene s;
  s.F21 = Fundamental(R21, t21);
  struct Entry {
    Eigen::Vector2d uv;
    int level;
    float angle;
    Descriptor d;
    int f1;  // >= 0: the true match of f1 keypoint f1; -2: a decoy
  };
  std::vector<Entry> entries;
  std::vector<int> masked2;  // entry indices whose keypoint is unusable
  int n_true = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector2d x1(ux(rng), uy(rng));
    const Eigen::Vector3d p_c2 = R21 * (depth(rng) * K.inverse() * x1.homogeneous()) + t21;
    if (p_c2.z() <= 0.1) continue;
    const Eigen::Vector2d x2 = (K * p_c2).hnormalized() + Eigen::Vector2d(noise(rng), noise(rng));
    if (!InBounds(x2, 10.0)) continue;
    const int l = level(rng);
    const float a1 = static_cast<float>(ang(rng));
    const Descriptor d1 = RandomDescriptor(rng);
    const int i1 = AddKeypoint(&s.f1, x1, l, a1, d1);
    if (n_true % 10 == 5) masked2.push_back(static_cast<int>(entries.size()));
    entries.push_back({x2, l, WrapDegrees(static_cast<double>(a1) + jitter(rng)), FlipBits(d1, flips(rng), rng), i1});
    if (n_true < 25) {
      Eigen::Vector2d decoy = x2 + Eigen::Vector2d(0.0, 25.0);
      if (!InBounds(decoy, 1.0)) decoy = x2 - Eigen::Vector2d(0.0, 25.0);
      entries.push_back({decoy, l, WrapDegrees(static_cast<double>(a1) + jitter(rng)), d1, -2});
    }
    ++n_true;
  }
  for (int i = 0; i < 150; ++i) {
    AddKeypoint(&s.f1, {ux(rng), uy(rng)}, level(rng), static_cast<float>(ang(rng)), RandomDescriptor(rng));
    entries.push_back({{ux(rng), uy(rng)}, level(rng), static_cast<float>(ang(rng)), RandomDescriptor(rng), -1});
  }
  std::vector<int> order(entries.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  s.use1.assign(s.f1.size(), 1);
  s.use2.assign(entries.size(), 1);
  for (const int e : order) {
    const Entry& en = entries[e];
    const int i2 = AddKeypoint(&s.f2, en.uv, en.level, en.angle, en.d);
    if (en.f1 == -2) s.decoys.insert(i2);
    if (en.f1 < 0) continue;
    if (std::find(masked2.begin(), masked2.end(), e) != masked2.end()) {
      s.use2[i2] = 0;
      s.unusable2.insert(i2);
    } else if (en.f1 % 10 == 0) {
      s.use1[en.f1] = 0;
      s.unusable1.insert(en.f1);
    } else {
      s.truth.emplace_back(en.f1, i2);
    }
  }
  BuildGrid(&s.f1);
  BuildGrid(&s.f2);
  return s;
}

TEST(SearchForTriangulation, FindsTruePairsAndRejectsDecoysOffTheEpipolarLine) {
  const TriangulationScene s = MakeTriangulationScene(21);
  ASSERT_GT(s.truth.size(), 250u);
  ASSERT_EQ(s.decoys.size(), 25u);
  // The decoys really are off the line: > 5 px, where the gate accepts < 1.96 sigma.
  for (const int i2 : s.decoys) {
    for (std::size_t i1 = 0; i1 < s.f1.size(); ++i1) {
      if (std::equal(s.f1.descriptor(i1), s.f1.descriptor(i1) + 32, s.f2.descriptor(i2))) {
        const Eigen::Vector3d l = s.F21 * s.f1.undistorted[i1].homogeneous();
        EXPECT_GT(std::abs(l.dot(s.f2.undistorted[i2].homogeneous())) / l.head<2>().norm(), 5.0);
      }
    }
  }
  const frontend::ScalePyramid pyramid = frontend::ScalePyramid::Make(8, 1.2);
  Matcher matcher = MakeMatcher();
  std::vector<std::pair<int, int>> pairs = {{-5, -5}};
  const int count = matcher.SearchForTriangulation(s.f1, s.f2, s.F21, nullptr, pyramid, s.use1, s.use2, &pairs);
  ASSERT_FALSE(pairs.empty());
  EXPECT_EQ(pairs.front(), std::make_pair(-5, -5));  // appended, not replaced
  EXPECT_EQ(count, static_cast<int>(pairs.size()) - 1);

  const std::set<std::pair<int, int>> truth(s.truth.begin(), s.truth.end());
  std::set<int> used2;
  int correct = 0;
  for (std::size_t p = 1; p < pairs.size(); ++p) {
    const auto [i1, i2] = pairs[p];
    EXPECT_TRUE(s.use1[i1] && s.use2[i2]) << i1 << " " << i2;
    EXPECT_EQ(s.decoys.count(i2), 0u) << "decoy " << i2 << " matched to " << i1;
    EXPECT_TRUE(used2.insert(i2).second) << "f2 keypoint " << i2 << " used twice";
    EXPECT_EQ(truth.count(pairs[p]), 1u) << "wrong pair " << i1 << " " << i2;
    correct += static_cast<int>(truth.count(pairs[p]));
  }
  EXPECT_GE(correct, static_cast<int>(std::ceil(0.98 * static_cast<double>(truth.size()))))
      << correct << " of " << truth.size();

  // All ISAs give the same pairs.
  for (const kernels::Isa isa : kernels::SupportedIsas()) {
    Matcher other = MakeMatcher(isa);
    std::vector<std::pair<int, int>> other_pairs = {{-5, -5}};
    other.SearchForTriangulation(s.f1, s.f2, s.F21, nullptr, pyramid, s.use1, s.use2, &other_pairs);
    EXPECT_EQ(other_pairs, pairs) << kernels::IsaName(isa);
  }
}

TEST(SearchForTriangulation, TheRatioTestRefusesATwinOnTheEpipolarLine) {
  // Sideways motion: epipolar lines are horizontal. A keypoint of image 1 has its true match in image 2 and, 60 px
  // along the same line, a twin (a repeated texture: one bit further in descriptor space). Without the ratio test
  // the nearer descriptor wins and a point is made at whichever depth it gives; with it, the pair is ambiguous. A
  // second detection of the same corner 2 px away (another level) is not a twin and does not count.
  const Eigen::Matrix3d K = Intrinsics();
  const Eigen::Vector3d t21(-0.3, 0.0, 0.0);
  const Eigen::Matrix3d F21 = Fundamental(Eigen::Matrix3d::Identity(), t21);
  std::mt19937 rng(5);
  const Descriptor d = RandomDescriptor(rng);
  frontend::FrameFeatures f1, f2;
  const Eigen::Vector2d x1(300.0, 200.0);
  AddKeypoint(&f1, x1, 0, 10.0f, d);
  const Eigen::Vector2d x2 = (K * (4.0 * K.inverse() * x1.homogeneous() + t21)).hnormalized();
  AddKeypoint(&f2, x2, 0, 10.0f, FlipBits(d, 4, rng));                          // 0: the match, 4 bits off
  AddKeypoint(&f2, x2 + Eigen::Vector2d(60.0, 0.0), 0, 10.0f, FlipBits(d, 5, rng));  // 1: the twin, 5 bits off
  BuildGrid(&f1);
  BuildGrid(&f2);
  const frontend::ScalePyramid pyramid = frontend::ScalePyramid::Make(8, 1.2);
  const std::vector<std::uint8_t> use1 = {1}, use2 = {1, 1};
  Matcher matcher = MakeMatcher();
  std::vector<std::pair<int, int>> pairs;
  EXPECT_EQ(matcher.SearchForTriangulation(f1, f2, F21, nullptr, pyramid, use1, use2, &pairs, 1.0), 1);
  EXPECT_EQ(pairs, (std::vector<std::pair<int, int>>{{0, 0}}));
  pairs.clear();
  EXPECT_EQ(matcher.SearchForTriangulation(f1, f2, F21, nullptr, pyramid, use1, use2, &pairs, 0.8), 0);  // 4 >= 0.8 * 5
  // A twin 20 bits off is no rival: 4 < 0.8 * 20.
  frontend::FrameFeatures g2;
  AddKeypoint(&g2, x2, 0, 10.0f, FlipBits(d, 4, rng));
  AddKeypoint(&g2, x2 + Eigen::Vector2d(60.0, 0.0), 0, 10.0f, FlipBits(d, 20, rng));
  // The same corner found again 2 px away at level 1, as close in descriptor space: the same feature, ignored.
  AddKeypoint(&g2, x2 + Eigen::Vector2d(2.0, 0.0), 1, 10.0f, FlipBits(d, 4, rng));
  BuildGrid(&g2);
  const std::vector<std::uint8_t> use3 = {1, 1, 1};
  pairs.clear();
  EXPECT_EQ(matcher.SearchForTriangulation(f1, g2, F21, nullptr, pyramid, use1, use3, &pairs, 0.8), 1);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_NE(pairs[0].second, 1);
}

TEST(SearchForTriangulation, RejectsKeypointsNearTheEpipole) {
  // Forward motion: the epipole is the principal point. A point 4 px from it in image 1 lands ~4.4 px from it in
  // image 2, inside 10 px; one far off-centre is kept.
  const Eigen::Matrix3d K = Intrinsics();
  const Eigen::Vector3d t21(0.0, 0.0, -0.5);
  const Eigen::Matrix3d F21 = Fundamental(Eigen::Matrix3d::Identity(), t21);
  const Eigen::Vector2d e2 = (K * t21).hnormalized();
  std::mt19937 rng(23);
  frontend::FrameFeatures f1, f2;
  for (const Eigen::Vector2d& x1 : {Eigen::Vector2d(K(0, 2) + 4.0, K(1, 2) + 1.0), Eigen::Vector2d(520.0, 330.0)}) {
    const Eigen::Vector3d p_c2 = 5.0 * K.inverse() * x1.homogeneous() + t21;
    const Descriptor d = RandomDescriptor(rng);
    AddKeypoint(&f1, x1, 0, 30.0f, d);
    AddKeypoint(&f2, (K * p_c2).hnormalized(), 0, 31.0f, FlipBits(d, 3, rng));
  }
  ASSERT_LT((f2.undistorted[0] - e2).norm(), 10.0);
  BuildGrid(&f1);
  BuildGrid(&f2);
  const frontend::ScalePyramid pyramid = frontend::ScalePyramid::Make(8, 1.2);
  const std::vector<std::uint8_t> use = {1, 1};
  Matcher matcher = MakeMatcher();
  std::vector<std::pair<int, int>> pairs;
  EXPECT_EQ(matcher.SearchForTriangulation(f1, f2, F21, &e2, pyramid, use, use, &pairs), 1);
  EXPECT_EQ(pairs, (std::vector<std::pair<int, int>>{{1, 1}}));
  pairs.clear();
  EXPECT_EQ(matcher.SearchForTriangulation(f1, f2, F21, nullptr, pyramid, use, use, &pairs), 2);
  EXPECT_EQ(pairs, (std::vector<std::pair<int, int>>{{0, 0}, {1, 1}}));
}

}  // namespace
}  // namespace attslam::matching
