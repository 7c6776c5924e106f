#include "runtime/io/simple_yaml.h"

#include <cmath>
#include <utility>

namespace attslam::io {
namespace {

struct YamlLine {
  long number = 0;
  int indent = 0;    // leading spaces
  std::string text;  // without indentation and comment
};

std::string Quote(std::string_view s) {
  return "'" + std::string(s) + "'";
}

// The line without its comment: '#' starts one at the line start or after a blank, outside quotes.
std::string_view WithoutComment(std::string_view s) {
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if ((c == '"' || c == '\'') &&
               (i == 0 || std::string_view(" \t[,:").find(s[i - 1]) != std::string_view::npos)) {
      quote = c;  // a quote opens a quoted scalar only at its start: "it's" in a plain scalar is an apostrophe
    } else if (c == '#' && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t')) {
      return s.substr(0, i);
    }
  }
  return s;
}

Result<std::vector<YamlLine>> LogicalLines(const TextFile& file) {
  std::vector<YamlLine> out;
  for (const TextLine& line : file.lines()) {
    std::string_view s = line.text;
    if (!s.empty() && s.front() == '%') continue;  // %YAML:1.0 and other directives
    const std::string_view content = Trim(WithoutComment(s));
    if (content.empty() || content == "---" || content == "...") continue;
    std::size_t indent = 0;
    while (indent < s.size() && (s[indent] == ' ' || s[indent] == '\t')) {
      if (s[indent] == '\t') return file.ErrorAt(line.number, "tab in indentation (YAML indents with spaces only)");
      ++indent;
    }
    out.push_back({line.number, static_cast<int>(indent), std::string(content)});
  }
  return out;
}

// A scalar: "double quoted" (with \" \\ \n \t escapes), 'single quoted' ('' is a quote) or plain.
Result<std::string> ParseScalar(const TextFile& file, long line, std::string_view s) {
  s = Trim(s);
  if (s.empty()) return std::string();
  const char first = s.front();
  if (first == '"' || first == '\'') {
    if (s.size() < 2 || s.back() != first) {
      return file.ErrorAt(line, "unterminated quoted scalar " + std::string(s) + " (expected a closing " +
                                    std::string(1, first) + " at the end)");
    }
    const std::string_view body = s.substr(1, s.size() - 2);
    std::string out;
    for (std::size_t i = 0; i < body.size(); ++i) {
      const char c = body[i];
      if (first == '"' && c == '\\' && i + 1 < body.size()) {
        const char e = body[++i];
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e;
      } else if (first == '\'' && c == '\'' && i + 1 < body.size() && body[i + 1] == '\'') {
        out += '\'';
        ++i;
      } else {
        out += c;
      }
    }
    return out;
  }
  if (std::string_view("{&*!|>@`").find(first) != std::string_view::npos) {
    return file.ErrorAt(line, "unsupported YAML syntax " + Quote(s) +
                                  " (this reader takes plain scalars, [flow, lists] and indented maps)");
  }
  if (s.find(": ") != std::string_view::npos) {
    return file.ErrorAt(line, "unexpected ': ' inside the value " + Quote(s) + " (quote it or put it on its own line)");
  }
  return std::string(s);
}

class Parser {
 public:
  Parser(const TextFile& file, std::vector<YamlLine> lines) : file_(file), lines_(std::move(lines)) {}

  Status ParseDocument(YamlNode& root) {
    root.kind = YamlNode::Kind::kMap;
    root.line = lines_.empty() ? 0 : lines_.front().number;
    if (lines_.empty()) return Status::Ok();
    if (lines_.front().indent != 0) {
      return file_.ErrorAt(lines_.front().number, "the first key is indented (expected it at column 1)");
    }
    ATTSLAM_RETURN_IF_ERROR(ParseMap(0, root));
    if (pos_ < lines_.size()) {
      return file_.ErrorAt(lines_[pos_].number, "unexpected indentation (expected a key at column 1)");
    }
    return Status::Ok();
  }

 private:
  Status ParseMap(int indent, YamlNode& map) {
    map.kind = YamlNode::Kind::kMap;
    while (pos_ < lines_.size()) {
      const YamlLine& l = lines_[pos_];
      if (l.indent < indent) return Status::Ok();
      if (l.indent > indent) {
        return file_.ErrorAt(l.number, "unexpected indentation: " + std::to_string(l.indent) +
                                           " spaces where the map's keys have " + std::to_string(indent));
      }
      if (l.text.front() == '-') {
        return file_.ErrorAt(l.number, "a sequence item " + Quote(l.text) + " where a 'key: value' was expected");
      }
      std::size_t colon = std::string::npos;
      for (std::size_t i = 0; i < l.text.size(); ++i) {
        if (l.text[i] == ':' && (i + 1 == l.text.size() || l.text[i + 1] == ' ')) {
          colon = i;
          break;
        }
      }
      if (colon == std::string::npos || colon == 0) {
        return file_.ErrorAt(l.number, "expected 'key: value', found " + Quote(l.text));
      }
      ATTSLAM_ASSIGN_OR_RETURN(std::string key, ParseScalar(file_, l.number, l.text.substr(0, colon)));
      if (map.Find(key) != nullptr) return file_.ErrorAt(l.number, "duplicate key " + Quote(key));
      const std::string value_text(Trim(std::string_view(l.text).substr(colon + 1)));
      const long line = l.number;
      ++pos_;

      YamlEntry entry{key, {}};
      entry.value.line = line;
      if (!value_text.empty()) {
        ATTSLAM_RETURN_IF_ERROR(ParseInlineValue(line, value_text, entry.value));
      } else if (pos_ < lines_.size() && lines_[pos_].text.front() == '-' && lines_[pos_].indent >= indent) {
        ATTSLAM_RETURN_IF_ERROR(ParseBlockList(lines_[pos_].indent, entry.value));
      } else if (pos_ < lines_.size() && lines_[pos_].indent > indent) {
        entry.value.line = lines_[pos_].number;
        ATTSLAM_RETURN_IF_ERROR(ParseMap(lines_[pos_].indent, entry.value));
      }  // else: an empty scalar
      map.entries.push_back(std::move(entry));
    }
    return Status::Ok();
  }

  Status ParseInlineValue(long line, const std::string& text, YamlNode& node) {
    if (text.front() != '[') {
      node.kind = YamlNode::Kind::kScalar;
      ATTSLAM_ASSIGN_OR_RETURN(node.scalar, ParseScalar(file_, line, text));
      return Status::Ok();
    }
    // A flow sequence, possibly continued on the following lines up to its ']'.
    node.kind = YamlNode::Kind::kList;
    std::string item;
    long item_line = line;
    char quote = 0;
    bool closed = false;
    auto flush = [&](bool last) -> Status {
      const std::string_view t = Trim(item);
      // "[]" and a trailing comma ("[1, 2,]") leave an empty last item, which YAML allows.
      if (t.empty() && last) return Status::Ok();
      if (t.empty()) return file_.ErrorAt(item_line, "empty item in the list (two commas in a row?)");
      ATTSLAM_ASSIGN_OR_RETURN(std::string value, ParseScalar(file_, item_line, t));
      node.items.push_back(std::move(value));
      node.item_lines.push_back(item_line);
      item.clear();
      return Status::Ok();
    };
    std::string piece = text.substr(1);
    long piece_line = line;
    while (true) {
      for (std::size_t i = 0; i < piece.size(); ++i) {
        const char c = piece[i];
        if (Trim(item).empty()) item_line = piece_line;
        if (quote != 0) {
          if (c == quote) quote = 0;
          item += c;
        } else if ((c == '"' || c == '\'') && Trim(item).empty()) {
          quote = c;
          item += c;
        } else if (c == ',') {
          ATTSLAM_RETURN_IF_ERROR(flush(false));
        } else if (c == ']') {
          ATTSLAM_RETURN_IF_ERROR(flush(true));
          const std::string_view rest = Trim(std::string_view(piece).substr(i + 1));
          if (!rest.empty()) {
            return file_.ErrorAt(piece_line, "unexpected " + Quote(rest) + " after the closing ']'");
          }
          closed = true;
          break;
        } else if (c == '[' || c == '{') {
          return file_.ErrorAt(piece_line, "nested sequences or maps inside a flow list are not supported");
        } else {
          item += c;
        }
      }
      if (closed) return Status::Ok();
      if (pos_ >= lines_.size()) {
        return file_.ErrorAt(line, "the list opened with '[' here has no closing ']'");
      }
      item += ' ';
      piece = lines_[pos_].text;
      piece_line = lines_[pos_].number;
      ++pos_;
    }
  }

  Status ParseBlockList(int indent, YamlNode& node) {
    node.kind = YamlNode::Kind::kList;
    while (pos_ < lines_.size() && lines_[pos_].indent == indent && lines_[pos_].text.front() == '-') {
      const YamlLine& l = lines_[pos_];
      if (l.text.size() > 1 && l.text[1] != ' ') {
        return file_.ErrorAt(l.number, "expected '- item', found " + Quote(l.text));
      }
      const std::string_view item = Trim(std::string_view(l.text).substr(1));
      if (!item.empty() && item.front() == '[') {
        return file_.ErrorAt(l.number, "nested sequences are not supported");
      }
      ATTSLAM_ASSIGN_OR_RETURN(std::string value, ParseScalar(file_, l.number, item));
      node.items.push_back(std::move(value));
      node.item_lines.push_back(l.number);
      ++pos_;
    }
    return Status::Ok();
  }

  const TextFile& file_;
  std::vector<YamlLine> lines_;
  std::size_t pos_ = 0;
};

}  // namespace

const YamlNode* YamlNode::Find(std::string_view key) const {
  if (kind != Kind::kMap) return nullptr;
  for (const YamlEntry& e : entries) {
    if (e.key == key) return &e.value;
  }
  return nullptr;
}

Result<YamlDocument> YamlDocument::Parse(const TextFile& file) {
  ATTSLAM_ASSIGN_OR_RETURN(std::vector<YamlLine> lines, LogicalLines(file));
  YamlDocument doc;
  doc.path_ = file.path();
  Parser parser(file, std::move(lines));
  ATTSLAM_RETURN_IF_ERROR(parser.ParseDocument(doc.root_));
  return doc;
}

Result<YamlDocument> YamlDocument::Read(const std::filesystem::path& path) {
  ATTSLAM_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(path));
  return Parse(file);
}

Result<const YamlNode*> YamlDocument::Require(const YamlNode& node, std::string_view key, std::string_view name,
                                              std::string_view expected) const {
  const YamlNode* value = node.Find(key);
  if (value == nullptr) {
    return Status::ParseErrorAt(path_, 0,
                                "missing field '" + std::string(name) + "' (expected " + std::string(expected) + ")");
  }
  return value;
}

Result<std::string> YamlDocument::GetString(const YamlNode& node, std::string_view key, std::string_view name) const {
  ATTSLAM_ASSIGN_OR_RETURN(const YamlNode* v, Require(node, key, name, "a text value"));
  if (v->kind != YamlNode::Kind::kScalar) {
    return ErrorAt(v->line, std::string(name) + ": expected a text value, found a list or map");
  }
  return v->scalar;
}

Result<double> YamlDocument::GetNumber(const YamlNode& node, std::string_view key, std::string_view name) const {
  ATTSLAM_ASSIGN_OR_RETURN(const YamlNode* v, Require(node, key, name, "a number"));
  const std::optional<double> d = v->kind == YamlNode::Kind::kScalar ? ParseDouble(v->scalar) : std::nullopt;
  if (!d || !std::isfinite(*d)) {
    return ErrorAt(v->line, std::string(name) + ": expected a finite number, found " +
                                (v->kind == YamlNode::Kind::kScalar ? Quote(v->scalar) : "a list or map"));
  }
  return *d;
}

Result<long long> YamlDocument::GetInteger(const YamlNode& node, std::string_view key, std::string_view name) const {
  ATTSLAM_ASSIGN_OR_RETURN(const YamlNode* v, Require(node, key, name, "an integer"));
  const std::optional<long long> i = v->kind == YamlNode::Kind::kScalar ? ParseInt64(v->scalar) : std::nullopt;
  if (!i) {
    return ErrorAt(v->line, std::string(name) + ": expected an integer, found " +
                                (v->kind == YamlNode::Kind::kScalar ? Quote(v->scalar) : "a list or map"));
  }
  return *i;
}

Result<std::vector<double>> YamlDocument::GetNumbers(const YamlNode& node, std::string_view key, std::string_view name,
                                                     std::size_t count, std::string_view what) const {
  ATTSLAM_ASSIGN_OR_RETURN(const YamlNode* v, Require(node, key, name, what));
  if (v->kind != YamlNode::Kind::kList) {
    return ErrorAt(v->line, std::string(name) + ": expected a list " + std::string(what) + ", found " +
                                (v->kind == YamlNode::Kind::kScalar ? Quote(v->scalar) : "a map"));
  }
  if (count > 0 && v->items.size() != count) {
    return ErrorAt(v->line, std::string(name) + ": expected " + std::to_string(count) + " numbers " +
                                std::string(what) + ", found " + std::to_string(v->items.size()));
  }
  std::vector<double> out;
  out.reserve(v->items.size());
  for (std::size_t i = 0; i < v->items.size(); ++i) {
    const std::optional<double> d = ParseDouble(v->items[i]);
    if (!d || !std::isfinite(*d)) {
      return ErrorAt(v->item_lines[i], std::string(name) + "[" + std::to_string(i) +
                                           "]: expected a finite number, found " + Quote(v->items[i]));
    }
    out.push_back(*d);
  }
  return out;
}

}  // namespace attslam::io
