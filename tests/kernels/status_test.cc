#include "kernels/common/status.h"

#include <gtest/gtest.h>

namespace attslam {
namespace {

Result<int> ParsePositive(int x) {
  if (x <= 0) return Status::InvalidArgument("x: must be > 0, got " + std::to_string(x));
  return x;
}

Result<int> Doubled(int x) {
  ATTSLAM_ASSIGN_OR_RETURN(const int v, ParsePositive(x));
  return 2 * v;
}

Status Check(int x) {
  ATTSLAM_RETURN_IF_ERROR(ParsePositive(x).status());
  return Status::Ok();
}

TEST(Status, ParseErrorNamesFileAndLine) {
  const Status s = Status::ParseErrorAt("gt.txt", 3, "expected 8 columns, found 7");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_EQ(s.message(), "gt.txt:3: expected 8 columns, found 7");
  EXPECT_EQ(s.ToString(), "parse error: gt.txt:3: expected 8 columns, found 7");
  EXPECT_EQ(s.WithContext("reading ground truth").message(), "reading ground truth: gt.txt:3: expected 8 columns, found 7");
  EXPECT_EQ(s.WithContext("ctx").code(), StatusCode::kParseError);
}

TEST(Status, ResultPropagation) {
  Result<int> ok = Doubled(4);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, 8);
  Result<int> bad = Doubled(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "x: must be > 0, got -1");
  EXPECT_TRUE(Check(1).ok());
  EXPECT_EQ(Check(0).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(ok.status().ok());
}

TEST(StatusDeathTest, ValueOfAnErrorAborts) {
  Result<int> bad = ParsePositive(0);
  EXPECT_DEATH((void)bad.value(), "Result::value\\(\\) on an error");
}

}  // namespace
}  // namespace attslam
