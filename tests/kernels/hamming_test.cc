// Every ISA variant of the Hamming kernels returns exactly what the scalar reference returns.
#include "kernels/orb/hamming.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace attslam::kernels::orb {
namespace {

std::vector<std::uint8_t> RandomBytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(byte(rng));
  return v;
}

TEST(Hamming, ScalarReferenceOnKnownValues) {
  std::uint8_t a[32] = {}, b[32] = {};
  EXPECT_EQ(u8_hamming256__scalar(a, b), 0u);
  for (auto& x : b) x = 0xff;
  EXPECT_EQ(u8_hamming256__scalar(a, b), 256u);
  b[0] = 0xfe;   // one bit equal
  b[31] = 0x7f;  // another
  EXPECT_EQ(u8_hamming256__scalar(a, b), 254u);
  // Bit-by-bit count as an independent reference.
  const auto r = RandomBytes(64, 7);
  unsigned bits = 0;
  for (int i = 0; i < 32; ++i) {
    for (int k = 0; k < 8; ++k) bits += ((r[i] ^ r[32 + i]) >> k) & 1u;
  }
  EXPECT_EQ(u8_hamming256__scalar(r.data(), r.data() + 32), bits);
}

class HammingIsa : public ::testing::TestWithParam<Isa> {};

TEST_P(HammingIsa, OneToOneEqualsScalar) {
  const HammingKernels k = SelectHammingKernels(GetParam());
  EXPECT_EQ(k.isa, GetParam());
  const auto data = RandomBytes(32 * 2001 + 1, 11);
  // Unaligned starts (offset 1) on purpose.
  for (std::size_t i = 0; i < 2000; ++i) {
    const std::uint8_t* a = data.data() + 1 + 32 * i;
    const std::uint8_t* b = data.data() + 1 + 32 * (i + 1);
    ASSERT_EQ(k.one(a, b), u8_hamming256__scalar(a, b)) << "pair " << i;
  }
  std::uint8_t zeros[32] = {}, ones[32];
  for (auto& x : ones) x = 0xff;
  EXPECT_EQ(k.one(zeros, ones), 256u);
}

TEST_P(HammingIsa, OneToManyEqualsScalarForEveryCountAndStride) {
  const HammingKernels k = SelectHammingKernels(GetParam());
  const auto query = RandomBytes(32, 3);
  for (std::size_t stride : {32u, 33u, 64u}) {
    const auto db = RandomBytes(stride * 67, static_cast<unsigned>(stride));
    for (std::size_t count = 0; count <= 67; ++count) {
      std::vector<std::uint32_t> got(count + 1, 0xdeadbeef), want(count + 1, 0xdeadbeef);
      k.many(query.data(), db.data(), count, stride, got.data());
      u8_hamming256_many__scalar(query.data(), db.data(), count, stride, want.data());
      ASSERT_EQ(got, want) << "stride " << stride << " count " << count;
      ASSERT_EQ(got[count], 0xdeadbeefu) << "wrote past the end";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllIsas, HammingIsa, ::testing::ValuesIn(SupportedIsas()),
                         [](const ::testing::TestParamInfo<Isa>& p) { return std::string(IsaName(p.param)); });

}  // namespace
}  // namespace attslam::kernels::orb
