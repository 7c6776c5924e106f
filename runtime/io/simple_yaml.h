// A parser for the small subset of YAML that EuRoC/ASL sensor.yaml files use, so that reading a dataset needs
// no YAML library:
//
//   %YAML:1.0                      directives and "---" / "..." markers are skipped
//   # comment                      '#' at the line start or after a blank starts a comment
//   key: scalar                    plain, "double-quoted" or 'single-quoted' scalars
//   key: [1, 2, 3,                 flow sequences of scalars, which may span lines
//         4, 5]
//   key:                           nested maps by indentation (spaces only)
//     sub: value
//   key:                           block sequences of scalars
//     - a
//
// Anything else (flow maps, anchors, block scalars, nested sequences, tabs in indentation) is rejected with
// "file:line: ..." naming what was found, instead of being misread.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/io/text_file.h"

namespace attslam::io {

struct YamlEntry;

struct YamlNode {
  enum class Kind { kScalar, kList, kMap };
  Kind kind = Kind::kScalar;
  long line = 0;                   // where the value starts, for messages
  std::string scalar;              // kScalar: the text, unquoted ("" for an empty value)
  std::vector<std::string> items;  // kList
  std::vector<long> item_lines;    // kList: the line of each item
  std::vector<YamlEntry> entries;  // kMap, in file order

  // The value of `key` in a map, or nullptr (also when this node is not a map).
  const YamlNode* Find(std::string_view key) const;
};

struct YamlEntry {
  std::string key;
  YamlNode value;
};

class YamlDocument {
 public:
  static Result<YamlDocument> Parse(const TextFile& file);
  static Result<YamlDocument> Read(const std::filesystem::path& path);

  const std::string& path() const { return path_; }
  const YamlNode& root() const { return root_; }

  // Typed access to `key` of the map `node`; `name` is how the key is shown in messages ("T_BS.data").
  // A missing key is "path: missing field 'name' (expected ...)", a bad one "path:line: name: expected ...,
  // found ...".
  Result<const YamlNode*> Require(const YamlNode& node, std::string_view key, std::string_view name,
                                  std::string_view expected) const;
  Result<std::string> GetString(const YamlNode& node, std::string_view key, std::string_view name) const;
  Result<double> GetNumber(const YamlNode& node, std::string_view key, std::string_view name) const;
  Result<long long> GetInteger(const YamlNode& node, std::string_view key, std::string_view name) const;
  // A list of finite numbers; `count` > 0 requires exactly that many, `what` describes them for messages.
  Result<std::vector<double>> GetNumbers(const YamlNode& node, std::string_view key, std::string_view name,
                                         std::size_t count, std::string_view what) const;

  Status ErrorAt(long line, std::string_view what) const { return Status::ParseErrorAt(path_, line, what); }

 private:
  std::string path_;
  YamlNode root_;
};

}  // namespace attslam::io
