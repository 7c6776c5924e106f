// Every ISA gives exactly the scalar reference's keypoints and descriptors on the 95 real EuRoC frames, and the
// extractor finds at least 95% of the 1000 requested features on each. Kernel-only (its own PNG reader), so the
// aarch64 build runs it under qemu for NEON.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "kernels/orb/orb_extractor.h"
#include "tests/kernels/orb/png_gray.h"
#include "tests/support/test_data.h"

namespace attslam::kernels::orb {
namespace {

std::vector<testing::TestImage> LoadFrames(const std::filesystem::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".png") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<testing::TestImage> frames(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::string error;
    EXPECT_TRUE(testing::ReadGrayPng(files[i], &frames[i], &error)) << error;
  }
  return frames;
}

TEST(OrbRealFrames, EveryIsaEqualsScalarAndFindsTheRequestedFeatures) {
  ATTSLAM_REQUIRE_SHARED_DATA(dir, "euroc/V1_01_micro/mav0/cam0/data");
  const std::vector<testing::TestImage> frames = LoadFrames(dir);
  ASSERT_EQ(frames.size(), 95u);
  ASSERT_EQ(frames[0].width, 752);
  ASSERT_EQ(frames[0].height, 480);
  const OrbExtractorOptions options;  // 1000 features, 8 levels, scale 1.2
  auto ref = std::move(OrbExtractor::Create(options, Isa::kScalar)).value();
  std::vector<std::unique_ptr<OrbExtractor>> others;
  for (Isa isa : SupportedIsas()) {
    if (isa != Isa::kScalar) others.push_back(std::move(OrbExtractor::Create(options, isa)).value());
  }
  std::size_t fewest = 100000;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    OrbFeatures want;
    ASSERT_TRUE(ref->Extract(frames[i].view(), &want).ok());
    fewest = std::min(fewest, want.size());
    EXPECT_GE(want.size(), 950u) << "frame " << i;
    for (const auto& ex : others) {
      OrbFeatures got;
      ASSERT_TRUE(ex->Extract(frames[i].view(), &got).ok());
      ASSERT_EQ(got.size(), want.size()) << IsaName(ex->isa()) << " frame " << i;
      for (std::size_t k = 0; k < got.size(); ++k) {
        const Keypoint &a = got.keypoints[k], &b = want.keypoints[k];
        ASSERT_TRUE(a.x == b.x && a.y == b.y && a.level == b.level && a.angle == b.angle && a.response == b.response &&
                    a.size == b.size)
            << IsaName(ex->isa()) << " frame " << i << " keypoint " << k;
      }
      ASSERT_EQ(got.descriptors, want.descriptors) << IsaName(ex->isa()) << " frame " << i;
    }
  }
  RecordProperty("fewest_keypoints", static_cast<int>(fewest));
}

}  // namespace
}  // namespace attslam::kernels::orb
