#include "runtime/io/text_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "tests/io/io_test_util.h"

namespace attslam::io {
namespace {

using ::testing::HasSubstr;

TEST(TextFile, LinesAreNumberedAndStripped) {
  const TextFile f = TextFile::FromString("a.txt", "one\r\ntwo\n\nfour");
  ASSERT_EQ(f.lines().size(), 4u);
  EXPECT_EQ(f.lines()[0].text, "one");
  EXPECT_EQ(f.lines()[1].number, 2);
  EXPECT_EQ(f.lines()[2].text, "");
  EXPECT_EQ(f.lines()[3].text, "four");
  EXPECT_EQ(f.ErrorAt(3, "bad").ToString(), "parse error: a.txt:3: bad");
  EXPECT_EQ(f.Error("empty").message(), "a.txt: empty");
  EXPECT_EQ(TextFile::Read("/nonexistent/x.txt").status().code(), StatusCode::kNotFound);
}

TEST(TextFile, Splitting) {
  EXPECT_EQ(SplitFields(" 1 2,3 ,\t4,,5 "), (std::vector<std::string_view>{"1", "2", "3", "4", "5"}));
  EXPECT_TRUE(SplitFields("  ").empty());
  EXPECT_EQ(SplitOn("a, b,,c ", ','), (std::vector<std::string_view>{"a", "b", "", "c"}));
  EXPECT_EQ(StripComment("1 2 # three"), "1 2");
  EXPECT_TRUE(IsBlankOrComment("   # x"));
  EXPECT_TRUE(IsBlankOrComment(" \t"));
  EXPECT_FALSE(IsBlankOrComment(" 1 # x"));
}

TEST(TextFile, Numbers) {
  EXPECT_EQ(ParseDouble("+1.5e-3"), 1.5e-3);
  EXPECT_EQ(ParseDouble("-0.28340811"), -0.28340811);
  EXPECT_FALSE(ParseDouble("1.5x").has_value());
  EXPECT_FALSE(ParseDouble("").has_value());
  EXPECT_FALSE(ParseDouble("1e999").has_value());
  EXPECT_EQ(ParseInt64("1403715273262142976"), 1403715273262142976LL);
  EXPECT_FALSE(ParseInt64("12.0").has_value());
  EXPECT_FALSE(ParseInt64("99999999999999999999").has_value());
}

TEST(ParseSecondsToNs, ExactDecimalParsing) {
  EXPECT_EQ(ParseSecondsToNs("1403715273.262142976"), 1403715273262142976LL);
  EXPECT_EQ(ParseSecondsToNs("1305031526.67147303"), 1305031526671473030LL);  // 8 decimals (slambook2)
  EXPECT_EQ(ParseSecondsToNs("1403715273.26214"), 1403715273262140000LL);
  EXPECT_EQ(ParseSecondsToNs("12"), 12000000000LL);
  EXPECT_EQ(ParseSecondsToNs("12."), 12000000000LL);
  EXPECT_EQ(ParseSecondsToNs(".5"), 500000000LL);
  EXPECT_EQ(ParseSecondsToNs("-0.5"), -500000000LL);
  EXPECT_EQ(ParseSecondsToNs("+0.000000001"), 1LL);
  EXPECT_EQ(ParseSecondsToNs("0"), 0LL);
  EXPECT_EQ(ParseSecondsToNs("1.037359e-01"), 103735900LL);  // KITTI times
  EXPECT_EQ(ParseSecondsToNs("4.540000e+02"), 454000000000LL);
  EXPECT_EQ(ParseSecondsToNs("1.403715273262142976E9"), 1403715273262142976LL);
  // More than nine decimals round to the nearest nanosecond.
  EXPECT_EQ(ParseSecondsToNs("0.0000000014"), 1LL);
  EXPECT_EQ(ParseSecondsToNs("0.0000000015"), 2LL);
  EXPECT_EQ(ParseSecondsToNs("0.00000000049"), 0LL);
  EXPECT_EQ(ParseSecondsToNs("1e-12"), 0LL);
  // A value a double could not hold exactly: 2^53 + 1 nanoseconds.
  EXPECT_EQ(ParseSecondsToNs("9007199.254740993"), 9007199254740993LL);
  EXPECT_EQ(ParseSecondsToNs("9223372036.854775807"), std::numeric_limits<std::int64_t>::max());
  EXPECT_FALSE(ParseSecondsToNs("9223372036.854775808").has_value());
  EXPECT_FALSE(ParseSecondsToNs("1e20").has_value());
  for (const char* bad : {"", ".", "-", "1.2.3", "1e", "1e+", "abc", "1,5", "nan", "0x10", "1 2"}) {
    EXPECT_FALSE(ParseSecondsToNs(bad).has_value()) << bad;
  }
}

TEST(FormatNsAsSeconds, NineDecimalsRoundTrip) {
  EXPECT_EQ(FormatNsAsSeconds(1403715273262142976LL), "1403715273.262142976");
  EXPECT_EQ(FormatNsAsSeconds(5), "0.000000005");
  EXPECT_EQ(FormatNsAsSeconds(-1500000000LL), "-1.500000000");
  EXPECT_EQ(FormatNsAsSeconds(std::numeric_limits<std::int64_t>::min()), "-9223372036.854775808");
  for (const long long t : {0LL, 1LL, -1LL, 999999999LL, 1305031526671473030LL, -7LL}) {
    EXPECT_EQ(ParseSecondsToNs(FormatNsAsSeconds(t)), t);
  }
  EXPECT_EQ(FormatDouble(0.878895), "0.878895");
  EXPECT_EQ(ParseDouble(FormatDouble(1.0 / 3.0)), 1.0 / 3.0);
}

TEST(WriteFileAtomic, ReplacesContentWithoutLeavingTemporaries) {
  testing::TempDir tmp;
  const auto path = tmp / "f.txt";
  ASSERT_TRUE(WriteFileAtomic(path, "first").ok());
  ASSERT_TRUE(WriteFileAtomic(path, "second\n").ok());
  EXPECT_EQ(testing::ReadText(path), "second\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(tmp.path()), std::filesystem::directory_iterator()), 1);
  const Status st = WriteFileAtomic(tmp / "no/such/dir/f.txt", "x");
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_THAT(st.message(), HasSubstr("no/such/dir/f.txt"));
}

}  // namespace
}  // namespace attslam::io
