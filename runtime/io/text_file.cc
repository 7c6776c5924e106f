#include "runtime/io/text_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <system_error>

namespace attslam::io {
namespace {

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

constexpr TimestampNs kNsMax = std::numeric_limits<TimestampNs>::max();

// value * 10 + digit without overflow past kNsMax.
bool AppendDigit(TimestampNs& value, int digit) {
  if (value > (kNsMax - digit) / 10) return false;
  value = value * 10 + digit;
  return true;
}

}  // namespace

Result<std::string> ReadFileBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status::NotFound(path.string() + ": file not found");
  if (std::filesystem::is_directory(path, ec)) {
    return Status::IoError(path.string() + ": is a folder, expected a text file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::IoError(path.string() + ": cannot open for reading: " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Status::IoError(path.string() + ": read failed");
  return buffer.str();
}

Result<TextFile> TextFile::Read(const std::filesystem::path& path) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  return FromString(path.string(), *bytes);
}

TextFile TextFile::FromString(std::string path, std::string_view content) {
  TextFile file;
  file.path_ = std::move(path);
  long number = 0;
  std::size_t start = 0;
  while (start < content.size()) {
    std::size_t end = content.find('\n', start);
    if (end == std::string_view::npos) end = content.size();
    std::string_view line = content.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    file.lines_.push_back({++number, std::string(line)});
    start = end + 1;
  }
  return file;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view StripComment(std::string_view s, char comment) {
  const std::size_t pos = s.find(comment);
  return Trim(pos == std::string_view::npos ? s : s.substr(0, pos));
}

bool IsBlankOrComment(std::string_view s, char comment) {
  const std::string_view t = Trim(s);
  return t.empty() || t.front() == comment;
}

std::vector<std::string_view> SplitFields(std::string_view s) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (IsSpace(s[i]) || s[i] == ',')) ++i;
    const std::size_t start = i;
    while (i < s.size() && !IsSpace(s[i]) && s[i] != ',') ++i;
    if (i > start) fields.push_back(s.substr(start, i - start));
  }
  return fields;
}

std::vector<std::string_view> SplitOn(std::string_view s, char sep) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = s.find(sep, start);
    if (end == std::string_view::npos) {
      fields.push_back(Trim(s.substr(start)));
      return fields;
    }
    fields.push_back(Trim(s.substr(start, end - start)));
    start = end + 1;
  }
}

std::optional<double> ParseDouble(std::string_view s) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  // ERANGE for a subnormal or overflowing value: from_chars leaves v unchanged then, so report it as bad text.
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<long long> ParseInt64(std::string_view s) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

// The number is sign * D * 10^(exponent - fraction_digits) seconds for the digit string D, so in nanoseconds
// it is D * 10^k with k = exponent - fraction_digits + 9. For k >= 0 that is D followed by k zeros; for k < 0
// the last -k digits of D are dropped, rounding on the first dropped digit.
std::optional<TimestampNs> ParseSecondsToNs(std::string_view s) {
  s = Trim(s);
  bool negative = false;
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  std::string digits;
  long fraction_digits = 0;
  std::size_t i = 0;
  bool any_digit = false;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') digits += s[i++], any_digit = true;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') digits += s[i++], ++fraction_digits, any_digit = true;
  }
  if (!any_digit) return std::nullopt;
  long exponent = 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool exp_negative = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) exp_negative = s[i++] == '-';
    if (i == s.size()) return std::nullopt;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
      exponent = exponent * 10 + (s[i++] - '0');
      if (exponent > 1000) return std::nullopt;  // far outside int64 nanoseconds either way
    }
    if (exp_negative) exponent = -exponent;
  }
  if (i != s.size()) return std::nullopt;

  const std::size_t first_nonzero = digits.find_first_not_of('0');
  if (first_nonzero == std::string::npos) return TimestampNs{0};
  digits.erase(0, first_nonzero);
  const long k = exponent - fraction_digits + 9;

  TimestampNs value = 0;
  if (k >= 0) {
    if (static_cast<long>(digits.size()) + k > 19) return std::nullopt;  // > 9.2e18 ns cannot fit
    for (char c : digits) {
      if (!AppendDigit(value, c - '0')) return std::nullopt;
    }
    for (long z = 0; z < k; ++z) {
      if (!AppendDigit(value, 0)) return std::nullopt;
    }
  } else {
    const long keep = static_cast<long>(digits.size()) + k;  // digits left of the nanosecond point
    for (long d = 0; d < keep; ++d) {
      if (!AppendDigit(value, digits[static_cast<std::size_t>(d)] - '0')) return std::nullopt;
    }
    const char first_dropped = keep >= 0 ? digits[static_cast<std::size_t>(keep)] : '0';
    if (first_dropped >= '5') {
      if (value == kNsMax) return std::nullopt;
      ++value;
    }
  }
  return negative ? -value : value;
}

std::string FormatNsAsSeconds(TimestampNs t_ns) {
  // Work on the magnitude in unsigned arithmetic so that INT64_MIN does not overflow.
  const bool negative = t_ns < 0;
  const std::uint64_t magnitude =
      negative ? static_cast<std::uint64_t>(-(t_ns + 1)) + 1u : static_cast<std::uint64_t>(t_ns);
  const std::uint64_t seconds = magnitude / 1000000000u;
  const std::uint64_t nanos = magnitude % 1000000000u;
  std::string frac = std::to_string(nanos);
  frac.insert(0, 9 - frac.size(), '0');
  return (negative ? "-" : "") + std::to_string(seconds) + "." + frac;
}

std::string FormatDouble(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  ATTSLAM_CHECK(ec == std::errc());
  return std::string(buf, ptr);
}

std::filesystem::path UniqueSiblingPath(const std::filesystem::path& path) {
  std::random_device rd;
  const std::uint64_t r = (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(getpid());
  char suffix[32];
  std::snprintf(suffix, sizeof(suffix), ".tmp-%016llx", static_cast<unsigned long long>(r));
  std::filesystem::path name = path.filename();
  if (name.empty()) name = path.parent_path().filename();  // "dir/" names dir itself
  const std::filesystem::path parent = path.filename().empty() ? path.parent_path().parent_path() : path.parent_path();
  return parent / ("." + name.string() + suffix);
}

Status WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path tmp = UniqueSiblingPath(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    return Status::IoError(path.string() + ": cannot create temporary file " + tmp.string() + ": " +
                           std::strerror(errno));
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string err = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return Status::IoError(path.string() + ": write failed: " + err);
    }
    written += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  const std::string sync_error = synced ? "" : std::strerror(errno);
  const bool closed = ::close(fd) == 0;
  if (!synced || !closed) {
    const std::string err = synced ? std::strerror(errno) : sync_error;
    ::unlink(tmp.c_str());
    return Status::IoError(path.string() + ": flush failed: " + err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Status::IoError(path.string() + ": cannot rename temporary file into place: " + err);
  }
  return Status::Ok();
}

}  // namespace attslam::io
