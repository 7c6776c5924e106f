#include "runtime/matching/matcher.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "tests/matching/test_frames.h"

namespace attslam::matching {
namespace {

using namespace attslam::matching::test_frames;  // NOLINT(build/namespaces)

// ---------------------------------------------------------------------------------------------------------------
// SearchForInitialization

TEST(SearchForInitialization, FindsTheTrueCorrespondencesOfAShiftedFrame) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(30.0, 722.0), uy(30.0, 450.0), noise(-0.5, 0.5), ang(0.0, 360.0),
      jitter(-2.0, 2.0);
  std::uniform_int_distribution<int> flips(0, 8), upper_level(1, 7);
  struct Entry {
    Eigen::Vector2d uv;
    int level;
    float angle;
    Descriptor d;
    int f1;
  };
  frontend::FrameFeatures f1, f2;
  std::vector<Entry> entries;
  const Eigen::Vector2d shift(6.0, -4.0);
  const int n = 600;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d uv(ux(rng), uy(rng));
    const int level = (rng() % 4 == 0) ? upper_level(rng) : 0;
    const float angle = static_cast<float>(ang(rng));
    const Descriptor d = RandomDescriptor(rng);
    AddKeypoint(&f1, uv, level, angle, d);
    entries.push_back({uv + shift + Eigen::Vector2d(noise(rng), noise(rng)), level,
                       WrapDegrees(static_cast<double>(angle) + 10.0 + jitter(rng)), FlipBits(d, flips(rng), rng), i});
  }
  for (int i = 0; i < 200; ++i) {  // distractors without a counterpart
    entries.push_back({Eigen::Vector2d(ux(rng), uy(rng)), 0, static_cast<float>(ang(rng)), RandomDescriptor(rng), -1});
  }
  std::shuffle(entries.begin(), entries.end(), rng);
  std::vector<int> truth(n, kNoMatch);
  for (const Entry& e : entries) {
    const int k = AddKeypoint(&f2, e.uv, e.level, e.angle, e.d);
    if (e.f1 >= 0) truth[e.f1] = k;
  }
  BuildGrid(&f1);
  BuildGrid(&f2);

  std::vector<Eigen::Vector2d> prev(f1.undistorted);
  std::vector<int> matches12;
  Matcher matcher = MakeMatcher();
  const int count = matcher.SearchForInitialization(f1, f2, &prev, 100.0, 0.9, &matches12);

  ASSERT_EQ(matches12.size(), f1.size());
  int level0 = 0, correct = 0, wrong = 0, matched = 0;
  std::set<int> used2;
  for (int i = 0; i < n; ++i) {
    const int m = matches12[i];
    if (f1.level(i) == 0) ++level0;
    if (m == kNoMatch) {
      EXPECT_EQ(prev[i], f1.undistorted[i]) << "unmatched keypoint " << i << " moved";
      continue;
    }
    ++matched;
    EXPECT_EQ(f1.level(i), 0) << "f1 keypoint " << i << " is not at level 0";
    EXPECT_EQ(f2.level(m), 0);
    EXPECT_TRUE(used2.insert(m).second) << "f2 keypoint " << m << " matched twice";
    EXPECT_EQ(prev[i], f2.undistorted[m]);
    (m == truth[i] ? correct : wrong)++;
  }
  EXPECT_EQ(count, matched);
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(correct, static_cast<int>(std::ceil(0.95 * level0))) << correct << " of " << level0;
}

TEST(SearchForInitialization, RespectsWindowLevelZeroRatioAndOneToOne) {
  std::mt19937 rng(11);
  frontend::FrameFeatures f1, f2;
  const float a = 45.0f;
  const Descriptor dA = RandomDescriptor(rng), dB = RandomDescriptor(rng), dC = RandomDescriptor(rng),
                   dD = RandomDescriptor(rng), dE = RandomDescriptor(rng);
  // A: its match is 30 px away.
  const int A = AddKeypoint(&f1, {100, 100}, 0, a, dA);
  const int A2 = AddKeypoint(&f2, {130, 100}, 0, a, FlipBits(dA, 2, rng));
  // B: level 0 in f1, its counterpart at level 1 in f2.  C: level 2 in f1.
  const int B = AddKeypoint(&f1, {300, 200}, 0, a, dB);
  AddKeypoint(&f2, {303, 200}, 1, a, FlipBits(dB, 2, rng));
  const int C = AddKeypoint(&f1, {500, 300}, 2, a, dC);
  AddKeypoint(&f2, {502, 300}, 0, a, FlipBits(dC, 2, rng));
  // D1 (first) and D2 both want the one f2 keypoint: D2 is closer in descriptor space and must end up with it.
  Descriptor dD1 = dD, dD2 = dD;
  dD1[0] ^= 0x07;  // 3 bits
  dD2[5] ^= 0x10;  // 1 bit
  const int D1 = AddKeypoint(&f1, {600, 100}, 0, a, dD1);
  const int D2 = AddKeypoint(&f1, {602, 101}, 0, a, dD2);
  const int Dk = AddKeypoint(&f2, {605, 100}, 0, a, dD);
  // E: two f2 candidates at distances 10 and 11, ambiguous at ratio 0.9.
  const int E = AddKeypoint(&f1, {100, 400}, 0, a, dE);
  AddKeypoint(&f2, {103, 400}, 0, a, FlipBits(dE, 10, rng));
  AddKeypoint(&f2, {97, 400}, 0, a, FlipBits(dE, 11, rng));
  BuildGrid(&f1);
  BuildGrid(&f2);
  Matcher matcher = MakeMatcher();

  std::vector<Eigen::Vector2d> prev(f1.undistorted);
  std::vector<int> m;
  EXPECT_EQ(matcher.SearchForInitialization(f1, f2, &prev, 20.0, 0.9, &m), 1);
  EXPECT_EQ(m[A], kNoMatch);  // outside the 20 px window
  EXPECT_EQ(m[B], kNoMatch);
  EXPECT_EQ(m[C], kNoMatch);
  EXPECT_EQ(m[D1], kNoMatch);
  EXPECT_EQ(m[D2], Dk);
  EXPECT_EQ(m[E], kNoMatch);
  EXPECT_EQ(prev[D1], f1.undistorted[D1]);
  EXPECT_EQ(prev[D2], f2.undistorted[Dk]);

  prev = f1.undistorted;
  EXPECT_EQ(matcher.SearchForInitialization(f1, f2, &prev, 40.0, 0.9, &m), 2);
  EXPECT_EQ(m[A], A2);
  EXPECT_EQ(m[B], kNoMatch);
  EXPECT_EQ(m[C], kNoMatch);
  EXPECT_EQ(m[D2], Dk);
  EXPECT_EQ(m[E], kNoMatch);
  // A looser ratio accepts E's better candidate.
  prev = f1.undistorted;
  EXPECT_EQ(matcher.SearchForInitialization(f1, f2, &prev, 40.0, 0.95, &m), 3);
  EXPECT_NE(m[E], kNoMatch);
  EXPECT_EQ(HammingRef(dE, DescriptorOf(f2, m[E])), 10);
}

// ---------------------------------------------------------------------------------------------------------------
// SearchByProjection

// The keypoint `ref` is matched to in `query` (kNoMatch if none), starting from no matches.
int ProjectOne(Matcher& matcher, const frontend::FrameFeatures& query, const ProjectedFeature& ref,
               const ProjectionSearchOptions& options = {}) {
  std::vector<int> owner(query.size(), kNoMatch);
  const int count = matcher.SearchByProjection(query, std::span<const ProjectedFeature>(&ref, 1), options, &owner);
  const auto it = std::find(owner.begin(), owner.end(), 0);
  EXPECT_EQ(count, it == owner.end() ? 0 : 1);
  return it == owner.end() ? kNoMatch : static_cast<int>(it - owner.begin());
}

TEST(SearchByProjection, RespectsRadiusLevelRangeAndMaxDistance) {
  std::mt19937 rng(3);
  frontend::FrameFeatures q;
  const Descriptor d0 = RandomDescriptor(rng), d1 = RandomDescriptor(rng), d2 = RandomDescriptor(rng);
  const int k0 = AddKeypoint(&q, {203, 203}, 0, 0.0f, FlipBits(d0, 4, rng));
  const int k1 = AddKeypoint(&q, {400, 200}, 3, 0.0f, FlipBits(d1, 4, rng));
  const int k2 = AddKeypoint(&q, {600, 200}, 0, 0.0f, FlipBits(d2, 30, rng));
  BuildGrid(&q);
  Matcher matcher = MakeMatcher();

  ProjectedFeature r;
  r.uv = {200, 200};
  r.descriptor = d0.data();
  r.radius = 3.5;  // max-norm: (3, 3) is inside although its Euclidean distance is 4.2
  EXPECT_EQ(ProjectOne(matcher, q, r), k0);
  r.radius = 2.5;
  EXPECT_EQ(ProjectOne(matcher, q, r), kNoMatch);

  r.uv = {400, 200};
  r.radius = 5.0;
  r.descriptor = d1.data();
  r.min_level = 0, r.max_level = 2;
  EXPECT_EQ(ProjectOne(matcher, q, r), kNoMatch);
  r.min_level = 3, r.max_level = 4;
  EXPECT_EQ(ProjectOne(matcher, q, r), k1);
  r.min_level = 0, r.max_level = -1;
  EXPECT_EQ(ProjectOne(matcher, q, r), k1);
  r.min_level = 4, r.max_level = -1;
  EXPECT_EQ(ProjectOne(matcher, q, r), kNoMatch);

  r.uv = {600, 200};
  r.min_level = 0, r.max_level = -1;
  r.descriptor = d2.data();
  ProjectionSearchOptions options;
  options.max_distance = 29;
  EXPECT_EQ(ProjectOne(matcher, q, r, options), kNoMatch);
  options.max_distance = 30;
  EXPECT_EQ(ProjectOne(matcher, q, r, options), k2);
}

TEST(SearchByProjection, RatioTestRejectsAmbiguousTwins) {
  std::mt19937 rng(5);
  const Descriptor d = RandomDescriptor(rng);
  // Two candidates at distances 10 and `second_bits` from the reference, the second at `second_level`.
  auto run = [&](int second_bits, int second_level, bool only_same_level) {
    frontend::FrameFeatures q;
    AddKeypoint(&q, {300, 300}, 1, 0.0f, FlipBits(d, 10, rng));
    AddKeypoint(&q, {302, 300}, second_level, 0.0f, FlipBits(d, second_bits, rng));
    BuildGrid(&q);
    Matcher matcher = MakeMatcher();
    ProjectedFeature r;
    r.uv = {301, 300};
    r.radius = 4.0;
    r.descriptor = d.data();
    ProjectionSearchOptions options;
    options.ratio = 0.8;
    options.ratio_only_same_level = only_same_level;
    return ProjectOne(matcher, q, r, options);
  };
  EXPECT_EQ(run(11, 1, true), kNoMatch);   // 10 >= 0.8 * 11 at the same level
  EXPECT_EQ(run(11, 2, true), 0);          // different levels: ORB-SLAM's rule skips the ratio test
  EXPECT_EQ(run(11, 2, false), kNoMatch);  // ... unless it applies to every pair
  EXPECT_EQ(run(40, 1, true), 0);          // 10 < 0.8 * 40
  EXPECT_EQ(run(40, 1, false), 0);
}

TEST(SearchByProjection, OrientationCheckRemovesInconsistentRotations) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> ang(0.0, 360.0), jitter(-1.5, 1.5);
  frontend::FrameFeatures q;
  std::vector<Descriptor> descs;
  std::vector<ProjectedFeature> refs;
  // 100 refs rotated by 20 degrees, 12 by 160 (>= 10% of 100: its bin survives), 6 by 250 (< 10%: removed), and
  // 3 without a reference angle, which the check ignores.
  const int kGroups[] = {100, 12, 6, 3};
  const double kRot[] = {20.0, 160.0, 250.0, 0.0};
  descs.reserve(121);
  for (int g = 0, i = 0; g < 4; ++g) {
    for (int j = 0; j < kGroups[g]; ++j, ++i) {
      const Eigen::Vector2d uv(30.0 + 40.0 * (i % 18), 30.0 + 40.0 * (i / 18));
      descs.push_back(RandomDescriptor(rng));
      ProjectedFeature r;
      r.uv = uv;
      r.radius = 5.0;
      r.descriptor = descs.back().data();
      r.angle = g < 3 ? static_cast<float>(ang(rng)) : -1.0f;
      const float query_angle =
          g < 3 ? WrapDegrees(static_cast<double>(r.angle) + kRot[g] + jitter(rng)) : static_cast<float>(ang(rng));
      AddKeypoint(&q, uv + Eigen::Vector2d(1.0, -1.0), 0, query_angle, FlipBits(descs.back(), 5, rng));
      refs.push_back(r);
    }
  }
  BuildGrid(&q);
  Matcher matcher = MakeMatcher();
  ProjectionSearchOptions options;
  options.check_orientation = true;
  std::vector<int> owner(q.size(), kNoMatch);
  EXPECT_EQ(matcher.SearchByProjection(q, refs, options, &owner), 115);
  for (int k = 0; k < 121; ++k) {
    const bool removed = k >= 112 && k < 118;
    EXPECT_EQ(owner[k], removed ? kNoMatch : k) << "keypoint " << k;
  }
  options.check_orientation = false;
  std::fill(owner.begin(), owner.end(), kNoMatch);
  EXPECT_EQ(matcher.SearchByProjection(q, refs, options, &owner), 121);
}

TEST(SearchByProjection, KeepsAlreadyMatchedKeypoints) {
  std::mt19937 rng(17);
  const Descriptor d = RandomDescriptor(rng);
  frontend::FrameFeatures q;
  AddKeypoint(&q, {300, 300}, 0, 0.0f, FlipBits(d, 2, rng));
  AddKeypoint(&q, {303, 300}, 0, 0.0f, FlipBits(d, 40, rng));
  BuildGrid(&q);
  Matcher matcher = MakeMatcher();
  ProjectedFeature r;
  r.uv = {301, 300};
  r.radius = 4.0;
  r.descriptor = d.data();
  std::vector<ProjectedFeature> refs = {r};

  std::vector<int> owner = {77, kNoMatch};
  EXPECT_EQ(matcher.SearchByProjection(q, refs, {}, &owner), 1);
  EXPECT_EQ(owner, (std::vector<int>{77, 0}));
  EXPECT_EQ(matcher.SearchByProjection(q, refs, {}, &owner), 0);
  EXPECT_EQ(owner, (std::vector<int>{77, 0}));
  // Within one call, a keypoint taken by an earlier reference is no longer free.
  refs.push_back(r);
  owner = {kNoMatch, kNoMatch};
  EXPECT_EQ(matcher.SearchByProjection(q, refs, {}, &owner), 2);
  EXPECT_EQ(owner, (std::vector<int>{0, 1}));
}

// ---------------------------------------------------------------------------------------------------------------
// FuseSearch and MostDistinctiveDescriptor

TEST(FuseSearch, PicksTheReprojectionConsistentKeypoint) {
  std::mt19937 rng(29);
  const Descriptor d0 = RandomDescriptor(rng), d1 = RandomDescriptor(rng), d2 = RandomDescriptor(rng),
                   d3 = RandomDescriptor(rng);
  frontend::FrameFeatures q;
  // Candidate 0 at (300, 200), levels 0..1: A is consistent; B is closer in descriptor space but 4 px off at
  // level 0 (chi^2 16); C has the exact descriptor at level 3, outside the level range.
  const int A = AddKeypoint(&q, {301, 200}, 1, 0.0f, FlipBits(d0, 20, rng));
  AddKeypoint(&q, {304, 200}, 0, 0.0f, FlipBits(d0, 5, rng));
  AddKeypoint(&q, {300.5, 200}, 3, 0.0f, d0);
  // Candidate 1 at (500, 200): 2.6 px is chi^2 6.76 at level 0 (rejected) but 4.69 at level 1 (sigma2 1.44).
  AddKeypoint(&q, {502.6, 200}, 0, 0.0f, FlipBits(d1, 3, rng));
  const int F = AddKeypoint(&q, {500, 202.6}, 1, 0.0f, FlipBits(d1, 10, rng));
  // Candidate 2: the only keypoint is 51 bits away.  Candidate 3 (level 0 only): the exact one is at level 1.
  AddKeypoint(&q, {650.5, 300}, 0, 0.0f, FlipBits(d2, 51, rng));
  AddKeypoint(&q, {650.5, 100}, 1, 0.0f, d3);
  BuildGrid(&q);

  auto candidate = [](Eigen::Vector2d uv, int level, const Descriptor& d) {
    FuseCandidate c;
    c.uv = uv;
    c.p_c = Eigen::Vector3d(0, 0, 1);
    c.radius = 6.0;
    c.predicted_level = level;
    c.descriptor = d.data();
    return c;
  };
  const std::vector<FuseCandidate> candidates = {candidate({300, 200}, 1, d0), candidate({500, 200}, 1, d1),
                                                 candidate({650, 300}, 1, d2), candidate({650, 100}, 0, d3)};
  const frontend::ScalePyramid pyramid = frontend::ScalePyramid::Make(8, 1.2);
  Matcher matcher = MakeMatcher();
  std::vector<int> best;
  matcher.FuseSearch(q, pyramid, candidates, &best);
  EXPECT_EQ(best, (std::vector<int>{A, F, kNoMatch, kNoMatch}));
}

TEST(MostDistinctiveDescriptor, PicksTheMedoid) {
  std::mt19937 rng(31);
  const Descriptor center = RandomDescriptor(rng);
  // Five members 4 bits from the centre on disjoint bits (8 from each other), the centre itself, two outliers.
  std::vector<Descriptor> set;
  for (int m = 0; m < 5; ++m) {
    Descriptor d = center;
    d[m] ^= 0x0F;
    set.push_back(d);
  }
  set.insert(set.begin() + 3, center);
  set.push_back(RandomDescriptor(rng));
  set.push_back(RandomDescriptor(rng));
  std::vector<const std::uint8_t*> rows;
  for (const Descriptor& d : set) rows.push_back(d.data());
  const Matcher matcher = MakeMatcher();
  std::vector<int> scratch;
  EXPECT_EQ(MostDistinctiveDescriptor(matcher, rows, &scratch), 3);
  std::rotate(rows.begin(), rows.begin() + 5, rows.end());  // the centre moves to index 6
  EXPECT_EQ(MostDistinctiveDescriptor(matcher, rows, &scratch), 6);
  EXPECT_EQ(MostDistinctiveDescriptor(matcher, std::span<const std::uint8_t* const>(rows.data(), 1), &scratch), 0);
  EXPECT_EQ(MostDistinctiveDescriptor(matcher, std::span<const std::uint8_t* const>(rows.data(), 2), &scratch), 0);
  EXPECT_EQ(MostDistinctiveDescriptor(matcher, {}, &scratch), kNoMatch);
}

}  // namespace
}  // namespace attslam::matching
