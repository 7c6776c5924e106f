#include "kernels/common/isa.h"

#include <gtest/gtest.h>

#include <cstdlib>

namespace attslam::kernels {
namespace {

TEST(Isa, ScalarIsAlwaysSupportedAndListedFirst) {
  const std::vector<Isa> isas = SupportedIsas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), Isa::kScalar);
  EXPECT_TRUE(IsaSupported(BestIsa()));
}

TEST(Isa, BuildArchitectureHasItsSimdLevel) {
#if defined(__aarch64__)
  EXPECT_TRUE(DetectCpuFeatures().neon);  // ASIMD is mandatory on aarch64
  EXPECT_EQ(BestIsa(), Isa::kNeon);
#endif
  CpuFeatures none;
  EXPECT_EQ(BestIsa(none), Isa::kScalar);
  CpuFeatures x86;
  x86.avx2 = true;
  EXPECT_EQ(BestIsa(x86), Isa::kAvx2);
}

TEST(Isa, ParseNamesAndRejectsUnavailable) {
  CpuFeatures none;
  Result<Isa> scalar = ParseIsa("scalar", none);
  ASSERT_TRUE(scalar.ok());
  EXPECT_EQ(*scalar, Isa::kScalar);
  Result<Isa> best = ParseIsa("auto", none);
  ASSERT_TRUE(best.ok());
  EXPECT_EQ(*best, Isa::kScalar);

  Result<Isa> avx2 = ParseIsa("avx2", none);
  ASSERT_FALSE(avx2.ok());
  EXPECT_EQ(avx2.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(avx2.status().message().find("avx2"), std::string::npos);

  Result<Isa> bogus = ParseIsa("sse9", none);
  ASSERT_FALSE(bogus.ok());
  EXPECT_EQ(bogus.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bogus.status().message().find("expected auto, scalar, avx2 or neon"), std::string::npos);
}

TEST(Isa, EnvironmentOverride) {
  ASSERT_EQ(setenv("ATTSLAM_ISA", "scalar", 1), 0);
  Result<Isa> forced = IsaFromEnvironment();
  ASSERT_TRUE(forced.ok());
  EXPECT_EQ(*forced, Isa::kScalar);

  ASSERT_EQ(setenv("ATTSLAM_ISA", "nonsense", 1), 0);
  Result<Isa> bad = IsaFromEnvironment();
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("ATTSLAM_ISA"), std::string::npos);

  ASSERT_EQ(unsetenv("ATTSLAM_ISA"), 0);
  Result<Isa> best = IsaFromEnvironment();
  ASSERT_TRUE(best.ok());
  EXPECT_EQ(*best, BestIsa());
}

}  // namespace
}  // namespace attslam::kernels
