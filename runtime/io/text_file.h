// Line-oriented text input and atomic text output shared by the dataset readers and writers.
//
// Every reader goes through TextFile so that each error names "file:line" (Status::ParseErrorAt) and says what
// was expected. Numbers are parsed with std::from_chars (locale independent, no silent partial parses);
// timestamps in seconds are parsed from their decimal digits straight into integer nanoseconds, never through a
// double, so "1403715273.262142976" keeps all of its nanoseconds.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/core/trajectory.h"

namespace attslam::io {

struct TextLine {
  long number = 0;   // 1-based line number in the file
  std::string text;  // without the line terminator ("\n" or "\r\n")
};

class TextFile {
 public:
  // Reads the whole file. NotFound when it does not exist, IoError when it cannot be read.
  static Result<TextFile> Read(const std::filesystem::path& path);
  // For tests and in-memory content; `path` is only used in messages.
  static TextFile FromString(std::string path, std::string_view content);

  const std::string& path() const { return path_; }
  const std::vector<TextLine>& lines() const { return lines_; }

  // "path:line: what" as a parse error.
  Status ErrorAt(long line, std::string_view what) const { return Status::ParseErrorAt(path_, line, what); }
  // "path: what" (no line: the problem concerns the whole file).
  Status Error(std::string_view what) const { return Status::ParseErrorAt(path_, 0, what); }

 private:
  std::string path_;
  std::vector<TextLine> lines_;
};

// The whole file as bytes. NotFound when it does not exist, IoError when it is a folder or cannot be read; each
// message starts with the path. (TextFile::Read is this, split into lines.)
Result<std::string> ReadFileBytes(const std::filesystem::path& path);

// Whitespace (space, tab, CR, LF) trimmed from both ends.
std::string_view Trim(std::string_view s);
// The text before the first `comment` character (the whole line when there is none), trimmed.
std::string_view StripComment(std::string_view s, char comment = '#');
// True for a line that is empty or only a comment after trimming.
bool IsBlankOrComment(std::string_view s, char comment = '#');

// Fields separated by any run of whitespace and/or commas ("1 2 3", "1,2,3", "1, 2, 3"). Used for TUM and
// KITTI, whose files come with either separator.
std::vector<std::string_view> SplitFields(std::string_view s);
// Fields separated by exactly one `sep` each, trimmed; empty fields are kept ("a,,b" has 3 fields). Used for
// EuRoC csv files, where a missing value must be an error rather than a shifted column.
std::vector<std::string_view> SplitOn(std::string_view s, char sep);

// The whole field as a number; nullopt for anything else (trailing characters, empty). Accepts a leading '+'.
// "nan" and "inf" parse: callers that need finite values check std::isfinite and say so.
std::optional<double> ParseDouble(std::string_view s);
std::optional<long long> ParseInt64(std::string_view s);

// A decimal number of seconds ("1403715273.262142976", "12", "-0.5", "1.037359e-01") to integer nanoseconds,
// computed on the digits: no rounding below 1 ns for up to 9 decimals; more decimals are rounded to the nearest
// nanosecond (half away from zero). nullopt when the text is not a number or overflows int64 nanoseconds.
std::optional<TimestampNs> ParseSecondsToNs(std::string_view s);
// Nanoseconds as seconds with exactly nine decimals: 1403715273262142976 -> "1403715273.262142976".
std::string FormatNsAsSeconds(TimestampNs t_ns);
// The shortest decimal text that parses back to exactly `v` (std::to_chars): lossless and still readable
// ("0.878895", not "0.87889500000000001").
std::string FormatDouble(double v);

// Writes `content` to a temporary file next to `path`, flushes it to disk and renames it over `path`, so a
// reader never sees a half-written file. The parent folder must exist.
Status WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

// A name for a temporary sibling of `path` that no other writer uses: "<dir>/.<name>.tmp-<random hex>".
std::filesystem::path UniqueSiblingPath(const std::filesystem::path& path);

}  // namespace attslam::io
