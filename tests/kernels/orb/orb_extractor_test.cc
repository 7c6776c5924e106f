// The ORB extractor end to end on synthetic frames: every ISA gives the scalar reference's keypoints and descriptors
// exactly (also on odd sizes and with two threads), options and images are validated, the budget follows
// ORB-SLAM's series, buffers are reused without allocating, and the descriptor is rotation-aware.
// tests/support/allocation_counter.h replaces operator new with std::malloc memory that its operator delete frees
// with std::free; GCC cannot see that pairing through inlined allocator code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include "kernels/orb/orb_extractor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "kernels/orb/hamming.h"
#include "tests/kernels/orb/orb_test_images.h"
#include "tests/support/allocation_counter.h"

namespace attslam::kernels::orb {
namespace {

using testing::SceneImage;
using testing::TestImage;

std::unique_ptr<OrbExtractor> Make(Isa isa, OrbExtractorOptions o = {}) {
  auto r = OrbExtractor::Create(o, isa);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return std::move(r).value();
}

void ExpectSameFeatures(const OrbFeatures& a, const OrbFeatures& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Keypoint &p = a.keypoints[i], &q = b.keypoints[i];
    ASSERT_TRUE(p.x == q.x && p.y == q.y && p.level == q.level && p.angle == q.angle && p.response == q.response &&
                p.size == q.size)
        << what << ": keypoint " << i << " (" << p.x << ", " << p.y << ", level " << p.level << ") vs (" << q.x << ", "
        << q.y << ", level " << q.level << ")";
  }
  ASSERT_EQ(a.descriptors, b.descriptors) << what;
}

TEST(OrbOptions, ValidateNamesTheField) {
  struct Case {
    void (*mutate)(OrbExtractorOptions&);
    const char* field;
  };
  const Case cases[] = {
      {[](OrbExtractorOptions& o) { o.features = 0; }, "features"},
      {[](OrbExtractorOptions& o) { o.scale_factor = 1.0f; }, "scale_factor"},
      {[](OrbExtractorOptions& o) { o.scale_factor = 2.5f; }, "scale_factor"},
      {[](OrbExtractorOptions& o) { o.levels = 0; }, "levels"},
      {[](OrbExtractorOptions& o) { o.ini_fast = 255; }, "ini_fast"},
      {[](OrbExtractorOptions& o) { o.min_fast = 30; }, "min_fast"},
      {[](OrbExtractorOptions& o) { o.edge_threshold = 10; }, "edge_threshold"},
      {[](OrbExtractorOptions& o) { o.patch_size = 21; }, "patch_size"},
      {[](OrbExtractorOptions& o) { o.cell_size = 2; }, "cell_size"},
      {[](OrbExtractorOptions& o) { o.regions_per_feature = 0.5f; }, "regions_per_feature"},
  };
  EXPECT_TRUE(OrbExtractorOptions{}.Validate().ok());
  for (const Case& c : cases) {
    OrbExtractorOptions o;
    c.mutate(o);
    const Status st = o.Validate();
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << c.field;
    EXPECT_NE(st.message().find(std::string("OrbExtractorOptions.") + c.field), std::string::npos) << st.message();
    EXPECT_FALSE(OrbExtractor::Create(o, Isa::kScalar).ok());
  }
}

TEST(OrbOptions, UnsupportedIsaIsAnError) {
  for (Isa isa : {Isa::kAvx2, Isa::kNeon}) {
    if (IsaSupported(isa)) continue;
    auto r = OrbExtractor::Create({}, isa);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kUnsupported);
  }
}

TEST(OrbOptions, FeaturesPerLevelFollowOrbSlamsGeometricSeries) {
  EXPECT_EQ(OrbFeaturesPerLevel(1000, 1.2f, 8), (std::vector<int>{217, 181, 151, 126, 105, 87, 73, 60}));
  EXPECT_EQ(OrbFeaturesPerLevel(500, 2.0f, 1), (std::vector<int>{500}));
  for (int n : {10, 333, 2000}) {
    const auto v = OrbFeaturesPerLevel(n, 1.3f, 6);
    int sum = 0;
    for (int x : v) sum += x;
    EXPECT_EQ(sum, n);
  }
}

TEST(OrbExtract, BadImagesGiveClearErrors) {
  OrbExtractorOptions o;
  o.edge_threshold = 19;  // the smallest border: 39x39 is the smallest image
  auto ex = Make(Isa::kScalar, o);
  OrbFeatures f;
  f.keypoints.resize(3);
  Status st = ex->Extract({nullptr, 100, 100, 100}, &f);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("null"), std::string::npos) << st.message();
  EXPECT_TRUE(f.keypoints.empty());

  const TestImage small = SceneImage(38, 200, 1);
  st = ex->Extract(small.view(), &f);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("38x200"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("smaller than the patch border"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("39x39"), std::string::npos) << st.message();

  const TestImage ok = SceneImage(100, 100, 2);
  ImageView bad_stride = ok.view();
  bad_stride.stride = 50;
  st = ex->Extract(bad_stride, &f);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("stride"), std::string::npos) << st.message();
  // The smallest valid image works.
  const TestImage tiny = SceneImage(39, 39, 3);
  EXPECT_TRUE(ex->Extract(tiny.view(), &f).ok());
}

class OrbExtractIsa : public ::testing::TestWithParam<Isa> {};

TEST_P(OrbExtractIsa, EqualsScalarReferenceOnSyntheticFramesOfOddSizes) {
  // ORB-SLAM's border and quadtree (down to the smallest image, 39x39), and the defaults.
  OrbExtractorOptions orb_slam;
  orb_slam.edge_threshold = 19;
  orb_slam.regions_per_feature = 1.0f;
  for (const OrbExtractorOptions& o : {orb_slam, OrbExtractorOptions{}}) {
    auto ref = Make(Isa::kScalar, o);
    auto ex = Make(GetParam(), o);
    const int sizes[][2] = {{752, 480}, {641, 397}, {333, 41}, {40, 300}, {101, 77}, {39, 39}, {47, 64}, {1023, 129}};
    unsigned seed = 10;
    for (const auto& s : sizes) {
      if (std::min(s[0], s[1]) < 2 * o.edge_threshold + 1) continue;
      const TestImage im = SceneImage(s[0], s[1], ++seed);
      OrbFeatures a, b;
      ASSERT_TRUE(ref->Extract(im.view(), &a).ok());
      ASSERT_TRUE(ex->Extract(im.view(), &b).ok());
      ExpectSameFeatures(
          a, b, std::to_string(s[0]) + "x" + std::to_string(s[1]) + " edge " + std::to_string(o.edge_threshold));
    }
  }
}

TEST_P(OrbExtractIsa, TwoThreadsEqualOneThread) {
  OrbExtractorOptions two;
  two.two_threads = true;
  auto one_thread = Make(GetParam());
  auto two_threads = Make(GetParam(), two);
  for (unsigned seed : {1u, 2u, 3u}) {
    const TestImage im = SceneImage(640, 360, seed);
    OrbFeatures a, b;
    ASSERT_TRUE(one_thread->Extract(im.view(), &a).ok());
    ASSERT_TRUE(two_threads->Extract(im.view(), &b).ok());
    ExpectSameFeatures(a, b, "seed " + std::to_string(seed));
  }
}

TEST_P(OrbExtractIsa, KeypointsAreInsideTheirLevelWithConsistentAttributes) {
  auto ex = Make(GetParam());
  const TestImage im = SceneImage(752, 480, 77);
  OrbFeatures f;
  ASSERT_TRUE(ex->Extract(im.view(), &f).ok());
  const auto levels = ex->Levels();
  ASSERT_EQ(levels.size(), 8u);
  EXPECT_GE(f.size(), 800u);  // a synthetic scene has fewer corners than a real one on the coarse levels
  EXPECT_EQ(f.descriptors.size(), 32 * f.size());
  std::vector<int> per_level(8, 0);
  int previous_level = 0;
  for (const Keypoint& kp : f.keypoints) {
    ASSERT_GE(kp.level, previous_level);  // level by level
    previous_level = kp.level;
    const OrbLevelInfo& L = levels[static_cast<std::size_t>(kp.level)];
    const float lx = (kp.x + 0.5f) / L.scale - 0.5f, ly = (kp.y + 0.5f) / L.scale - 0.5f;
    EXPECT_NEAR(lx, std::round(lx), 2e-3);
    const double e = ex->options().edge_threshold;
    EXPECT_GE(lx, e - 1e-3);
    EXPECT_LT(lx, L.width - e + 1e-3);
    EXPECT_GE(ly, e - 1e-3);
    EXPECT_LT(ly, L.height - e + 1e-3);
    EXPECT_FLOAT_EQ(kp.size, 31.0f * L.scale);
    EXPECT_GE(kp.angle, 0.0f);
    EXPECT_LT(kp.angle, 360.0f);
    EXPECT_GT(kp.response, 7.0f);
    ++per_level[static_cast<std::size_t>(kp.level)];
  }
  for (int l = 0; l < 8; ++l)
    EXPECT_LE(per_level[static_cast<std::size_t>(l)], levels[static_cast<std::size_t>(l)].budget + 3) << l;
  EXPECT_GE(per_level[0], levels[0].budget);
}

TEST_P(OrbExtractIsa, WarmExtractorDoesNotAllocate) {
  for (bool two : {false, true}) {
    OrbExtractorOptions o;
    o.two_threads = two;
    auto ex = Make(GetParam(), o);
    const TestImage a = SceneImage(752, 480, 5), b = SceneImage(752, 480, 6);
    OrbFeatures f;
    for (int warm = 0; warm < 2; ++warm) {
      ASSERT_TRUE(ex->Extract(a.view(), &f).ok());
      ASSERT_TRUE(ex->Extract(b.view(), &f).ok());
    }
    using attslam::testing::AllocationCounter;
    AllocationCounter::Reset();
    AllocationCounter::Arm(true);
    for (int r = 0; r < 3; ++r) {
      ASSERT_TRUE(ex->Extract(a.view(), &f).ok());
      ASSERT_TRUE(ex->Extract(b.view(), &f).ok());
    }
    AllocationCounter::Arm(false);
    EXPECT_EQ(AllocationCounter::Count(), 0) << (two ? "two threads" : "one thread");
  }
}

TEST_P(OrbExtractIsa, OrientationAndDescriptorFollowARotationOfTheImage) {
  // Rotating the image by 90 degrees clockwise maps level-0 pixel (x, y) to (h - 1 - y, x): FAST scores and moments
  // rotate exactly, the angle grows by 90 degrees and the steered descriptor stays nearly the same.
  const TestImage im = SceneImage(400, 400, 31, 0);
  TestImage rot = im;
  for (int y = 0; y < 400; ++y) {
    for (int x = 0; x < 400; ++x) rot.at(399 - y, x) = im.pixels[static_cast<std::size_t>(y * im.stride + x)];
  }
  auto ex = Make(GetParam());
  OrbFeatures a, b;
  ASSERT_TRUE(ex->Extract(im.view(), &a).ok());
  ASSERT_TRUE(ex->Extract(rot.view(), &b).ok());
  int matched = 0, close = 0;
  long distance = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Keypoint& p = a.keypoints[i];
    if (p.level != 0) continue;
    for (std::size_t j = 0; j < b.size(); ++j) {
      const Keypoint& q = b.keypoints[j];
      if (q.level != 0 || q.x != 399 - p.y || q.y != p.x) continue;
      ++matched;
      const float turn = std::fmod(q.angle - p.angle + 720.0f, 360.0f);
      close += std::abs(turn - 90.0f) < 0.01f ? 1 : 0;
      distance += u8_hamming256__scalar(a.descriptor(i), b.descriptor(j));
    }
  }
  ASSERT_GT(matched, 50);
  EXPECT_EQ(close, matched);
  EXPECT_LT(static_cast<double>(distance) / matched, 12.0);  // of 256 bits; unrelated descriptors differ by ~128
}

INSTANTIATE_TEST_SUITE_P(AllIsas, OrbExtractIsa, ::testing::ValuesIn(SupportedIsas()),
                         [](const ::testing::TestParamInfo<Isa>& p) { return std::string(IsaName(p.param)); });

}  // namespace
}  // namespace attslam::kernels::orb
