#include "runtime/io/simple_yaml.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/io/io_test_util.h"

namespace attslam::io {
namespace {

using ::testing::HasSubstr;

Result<YamlDocument> Parse(std::string_view text) {
  return YamlDocument::Parse(TextFile::FromString("t.yaml", text));
}
std::string Error(std::string_view text) {
  return Parse(text).status().message();
}

TEST(SimpleYaml, ParsesTheEurocSubset) {
  const Result<YamlDocument> doc = Parse(testing::kEurocSensorYaml);
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  const YamlNode& root = doc->root();
  ASSERT_EQ(root.entries.size(), 9u);
  EXPECT_EQ(root.Find("comment")->scalar, "VI-Sensor cam0 (MT9M034)");
  EXPECT_EQ(root.Find("rate_hz")->scalar, "20");
  const YamlNode* tbs = root.Find("T_BS");
  ASSERT_NE(tbs, nullptr);
  EXPECT_EQ(tbs->kind, YamlNode::Kind::kMap);
  EXPECT_EQ(tbs->Find("cols")->scalar, "4");
  const YamlNode* data = tbs->Find("data");
  ASSERT_EQ(data->kind, YamlNode::Kind::kList);
  ASSERT_EQ(data->items.size(), 16u);
  EXPECT_EQ(data->items[4], "0.999557249008");
  EXPECT_EQ(data->item_lines[4], 10);
  EXPECT_EQ(data->items[15], "1.0");
  EXPECT_EQ(data->item_lines[15], 12);
  const YamlNode* intr = root.Find("intrinsics");
  ASSERT_EQ(intr->items.size(), 4u);  // the trailing "#fu, fv, cu, cv" is a comment
  EXPECT_EQ(intr->line, 18);
}

TEST(SimpleYaml, ScalarsListsAndDirectives) {
  const Result<YamlDocument> doc = Parse(
      "%YAML:1.0\n---\na: \"x # not a comment\"  # comment\nb: 'it''s'\nc:\nd: []\ne: [1, 2,]\n"
      "f:\n  - one\n  - two\ng:\n- three\nh: 1.5e-3\ni: it's plain # comment\nj: [it's, 'a, b']\n");
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  const YamlNode& r = doc->root();
  EXPECT_EQ(r.Find("a")->scalar, "x # not a comment");
  EXPECT_EQ(r.Find("b")->scalar, "it's");
  EXPECT_EQ(r.Find("c")->kind, YamlNode::Kind::kScalar);
  EXPECT_EQ(r.Find("c")->scalar, "");
  EXPECT_EQ(r.Find("d")->kind, YamlNode::Kind::kList);
  EXPECT_TRUE(r.Find("d")->items.empty());
  EXPECT_EQ(r.Find("e")->items, (std::vector<std::string>{"1", "2"}));
  EXPECT_EQ(r.Find("f")->items, (std::vector<std::string>{"one", "two"}));
  EXPECT_EQ(r.Find("g")->items, (std::vector<std::string>{"three"}));
  EXPECT_EQ(doc->GetNumber(r, "h", "h").value(), 1.5e-3);
  EXPECT_EQ(r.Find("i")->scalar, "it's plain");
  EXPECT_EQ(r.Find("j")->items, (std::vector<std::string>{"it's", "a, b"}));
  EXPECT_THAT(doc->GetNumber(r, "a", "a").status().message(), HasSubstr("t.yaml:3: a: expected a finite number"));
  EXPECT_THAT(doc->GetInteger(r, "h", "h").status().message(),
              HasSubstr("t.yaml:13: h: expected an integer, found '1.5e-3'"));
  EXPECT_THAT(doc->GetNumbers(r, "e", "e", 3, "[x, y, z]").status().message(),
              HasSubstr("t.yaml:7: e: expected 3 numbers [x, y, z], found 2"));
  EXPECT_THAT(doc->GetString(r, "zz", "zz").status().message(), HasSubstr("t.yaml: missing field 'zz'"));
}

TEST(SimpleYaml, RejectsWhatItDoesNotUnderstandWithTheLine) {
  EXPECT_THAT(Error("a: 1\n\tb: 2\n"), HasSubstr("t.yaml:2: tab in indentation"));
  EXPECT_THAT(Error("a: 1\n  b: 2\n"), HasSubstr("t.yaml:2: unexpected indentation"));
  EXPECT_THAT(Error("a: 1\njust text\n"), HasSubstr("t.yaml:2: expected 'key: value', found 'just text'"));
  EXPECT_THAT(Error("a: 1\na: 2\n"), HasSubstr("t.yaml:2: duplicate key 'a'"));
  EXPECT_THAT(Error("a: {x: 1}\n"), HasSubstr("t.yaml:1: unsupported YAML syntax"));
  EXPECT_THAT(Error("a: [1, [2]]\n"), HasSubstr("t.yaml:1: nested sequences"));
  EXPECT_THAT(Error("a: [1,\n 2\n"), HasSubstr("t.yaml:1: the list opened with '[' here has no closing ']'"));
  EXPECT_THAT(Error("a: [1, 2] x\n"), HasSubstr("t.yaml:1: unexpected 'x' after the closing ']'"));
  EXPECT_THAT(Error("a: [1,, 2]\n"), HasSubstr("t.yaml:1: empty item"));
  EXPECT_THAT(Error("a: \"open\n"), HasSubstr("t.yaml:1: unterminated quoted scalar"));
  EXPECT_THAT(Error("a: b: c\n"), HasSubstr("t.yaml:1: unexpected ': '"));
  EXPECT_THAT(Error("  a: 1\n"), HasSubstr("t.yaml:1: the first key is indented"));
  EXPECT_THAT(Error("a:\n  b: 1\n c: 2\n"), HasSubstr("t.yaml:3: unexpected indentation"));
}

}  // namespace
}  // namespace attslam::io
