// Status and Result<T>: the error channel for what the world can do wrong (files, data, numerics).
//
// Two channels, as in Ceres and basalt: programmer errors abort (assert / ATTSLAM_CHECK); anything a user can
// cause (a missing file, a corrupt row, a singular system) is a Status with a message that names the file, line
// or field and says what was expected. Numerical failure is a state, never an exception.
//
// This header lives in kernels/common because kernels/ is the lowest layer: runtime/ may use kernels/, never the
// other way round, and both need the same vocabulary.
#pragma once

#include <cassert>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace attslam {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // a bad option or argument (names the field)
  kNotFound,         // a file or folder that is not there
  kParseError,       // a file whose content is not what was expected (names file and line)
  kIoError,          // a read or write that failed
  kOutOfRange,       // e.g. no overlap in time between two trajectories
  kNumerical,        // a numerical failure: not positive definite, degenerate geometry
  kUnsupported,      // e.g. an ISA or format version this build does not have
  kCancelled,        // the user interrupted the work
  kInternal,
};

std::string_view StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }
  static Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status ParseError(std::string m) { return {StatusCode::kParseError, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status OutOfRange(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
  static Status Numerical(std::string m) { return {StatusCode::kNumerical, std::move(m)}; }
  static Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
  static Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

  // "path:line: what" — the form editors and terminals turn into a link.
  static Status ParseErrorAt(std::string_view path, long line, std::string_view what);

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "parse error: path:3: expected 8 columns, found 7"
  std::string ToString() const;

  // Prefix the message with context, keeping the code: st.WithContext("reading ground truth").
  Status WithContext(std::string_view context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// A value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}         // NOLINT(google-explicit-constructor): return value;
  Result(Status status) : v_(std::move(status)) {   // NOLINT(google-explicit-constructor): return Status::...;
    assert(!std::get<Status>(v_).ok() && "a Result built from a Status must carry an error");
  }

  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }

  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(v_);
  }
  T& value() & { return checked(); }
  const T& value() const& { return const_cast<Result*>(this)->checked(); }
  T&& value() && { return std::move(checked()); }
  T* operator->() { return &checked(); }
  const T* operator->() const { return &const_cast<Result*>(this)->checked(); }
  T& operator*() & { return checked(); }
  const T& operator*() const& { return const_cast<Result*>(this)->checked(); }

 private:
  T& checked() {
    if (!ok()) {
      std::fprintf(stderr, "attslam: Result::value() on an error: %s\n", std::get<Status>(v_).ToString().c_str());
      std::abort();
    }
    return std::get<T>(v_);
  }
  std::variant<T, Status> v_;
};

}  // namespace attslam

// Propagate an error Status from an expression that yields a Status.
#define ATTSLAM_RETURN_IF_ERROR(expr)            \
  do {                                           \
    ::attslam::Status attslam_status_ = (expr);  \
    if (!attslam_status_.ok()) return attslam_status_; \
  } while (0)

#define ATTSLAM_CONCAT_INNER_(a, b) a##b
#define ATTSLAM_CONCAT_(a, b) ATTSLAM_CONCAT_INNER_(a, b)
// ATTSLAM_ASSIGN_OR_RETURN(auto x, ReadThing(path)); binds x or returns the error.
#define ATTSLAM_ASSIGN_OR_RETURN(lhs, expr) \
  ATTSLAM_ASSIGN_OR_RETURN_IMPL_(ATTSLAM_CONCAT_(attslam_result_, __LINE__), lhs, expr)
#define ATTSLAM_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                   \
  if (!tmp.ok()) return tmp.status();                  \
  lhs = std::move(tmp).value()

// Programmer errors: always checked, also in release builds, because a wrong index in a kernel is worse than
// an abort with a message.
#define ATTSLAM_CHECK(cond)                                                                  \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      std::fprintf(stderr, "attslam: check failed at %s:%d: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                          \
    }                                                                                        \
  } while (0)
