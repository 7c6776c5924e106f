#include "kernels/ba/bal_reader.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string_view>

#include "kernels/ba/rotation.h"

namespace attslam::kernels::ba {
namespace {

// Whitespace-separated tokens with the line each one is on.
class Tokenizer {
 public:
  explicit Tokenizer(std::string text) : text_(std::move(text)) {}

  // The next token, or an empty view at the end of the file. Sets line() to the token's line.
  std::string_view Next() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    token_line_ = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    return std::string_view(text_).substr(start, pos_ - start);
  }
  long line() const { return token_line_; }
  long last_line() const { return line_; }

 private:
  static bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
  std::string text_;
  std::size_t pos_ = 0;
  long line_ = 1;
  long token_line_ = 1;
};

class BalParser {
 public:
  BalParser(std::string path, std::string text) : path_(std::move(path)), tok_(std::move(text)) {}

  Result<Problem> Parse() {
    long counts[3];
    const char* names[3] = {"num_cameras", "num_points", "num_observations"};
    for (int i = 0; i < 3; ++i) {
      ATTSLAM_ASSIGN_OR_RETURN(counts[i], Int(std::string("header field ") + names[i]));
      if (counts[i] < 1 || counts[i] > 1'000'000'000) {
        return Error(tok_.line(),
                     std::string("header: ") + names[i] + " must be in [1, 1e9], got " + std::to_string(counts[i]));
      }
    }
    Problem p;
    p.model = CameraModel::kBal;
    p.cameras.resize(counts[0]);
    p.points.resize(counts[1]);
    p.observations.resize(counts[2]);
    for (long i = 0; i < counts[2]; ++i) {
      const std::string what = "observation " + std::to_string(i) + " of " + std::to_string(counts[2]);
      ATTSLAM_ASSIGN_OR_RETURN(const long cam,
                               Int(what + ", camera index", " (does the header's num_observations match the data?)"));
      const long line = tok_.line();
      ATTSLAM_ASSIGN_OR_RETURN(const long pt, Int(what + ", point index"));
      ATTSLAM_ASSIGN_OR_RETURN(const double x, Double(what + ", x"));
      ATTSLAM_ASSIGN_OR_RETURN(const double y, Double(what + ", y"));
      if (tok_.line() != line) {
        return Error(line, what +
                               ": expected 4 values 'camera_index point_index x y' on one line (do the counts "
                               "in the header match the data?)");
      }
      if (cam < 0 || cam >= counts[0]) {
        return Error(line, what + ": camera index " + std::to_string(cam) + " out of range [0, " +
                               std::to_string(counts[0]) + ")");
      }
      if (pt < 0 || pt >= counts[1]) {
        return Error(line, what + ": point index " + std::to_string(pt) + " out of range [0, " +
                               std::to_string(counts[1]) + ")");
      }
      Observation& o = p.observations[i];
      o.camera = static_cast<int>(cam);
      o.point = static_cast<int>(pt);
      o.uv = Eigen::Vector2d(x, y);
    }
    const char* cam_fields[9] = {
        "rotation x", "rotation y", "rotation z", "translation x", "translation y", "translation z", "f", "k1", "k2"};
    for (long c = 0; c < counts[0]; ++c) {
      double v[9];
      for (int k = 0; k < 9; ++k) {
        ATTSLAM_ASSIGN_OR_RETURN(v[k], Double("camera " + std::to_string(c) + " of " + std::to_string(counts[0]) +
                                              ", " + cam_fields[k] + " (value " + std::to_string(k + 1) + " of 9)"));
      }
      Camera& cam = p.cameras[c];
      cam.q_c_w = QuaternionFromAngleAxis(Eigen::Vector3d(v[0], v[1], v[2]));
      cam.t_c_w = Eigen::Vector3d(v[3], v[4], v[5]);
      cam.intrinsics = {v[6], v[7], v[8], 0.0};
    }
    for (long j = 0; j < counts[1]; ++j) {
      double v[3];
      for (int k = 0; k < 3; ++k) {
        ATTSLAM_ASSIGN_OR_RETURN(v[k], Double("point " + std::to_string(j) + " of " + std::to_string(counts[1]) +
                                              ", coordinate " + std::to_string(k + 1) + " of 3"));
      }
      p.points[j].p_w = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    const std::string_view extra = tok_.Next();
    if (!extra.empty()) {
      return Error(tok_.line(), "unexpected data '" + std::string(extra.substr(0, 32)) + "' after the " +
                                    std::to_string(counts[1]) +
                                    " points the header announced (the counts in the "
                                    "header do not match the data)");
    }
    return p;
  }

 private:
  Status Error(long line, const std::string& what) const { return Status::ParseErrorAt(path_, line, what); }

  Result<std::string_view> Token(const std::string& what) {
    const std::string_view t = tok_.Next();
    if (t.empty()) {
      return Error(tok_.last_line(), "unexpected end of file: expected " + what +
                                         " (the file is truncated, or the "
                                         "header announces more data than there is)");
    }
    return t;
  }
  Result<long> Int(const std::string& what, const char* hint = "") {
    ATTSLAM_ASSIGN_OR_RETURN(const std::string_view t, Token(what));
    long v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size()) {
      return Error(tok_.line(), what + ": expected an integer, found '" + std::string(t.substr(0, 32)) + "'" + hint);
    }
    return v;
  }
  Result<double> Double(const std::string& what) {
    ATTSLAM_ASSIGN_OR_RETURN(const std::string_view t, Token(what));
    double v = 0.0;
    const char* first = t.data();
    if (*first == '+') ++first;  // from_chars does not take a leading '+'
    const auto [end, ec] = std::from_chars(first, t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size()) {
      return Error(tok_.line(), what + ": expected a number, found '" + std::string(t.substr(0, 32)) + "'");
    }
    if (!std::isfinite(v)) {
      return Error(tok_.line(), what + ": not a finite number ('" + std::string(t.substr(0, 32)) + "')");
    }
    return v;
  }

  std::string path_;
  Tokenizer tok_;
};

}  // namespace

Result<Problem> ReadBalProblem(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open the BAL problem file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Status::IoError(path + ": read failed");
  return BalParser(path, std::move(ss).str()).Parse();
}

Status WriteBalProblem(const std::string& path, const Problem& p) {
  if (p.model != CameraModel::kBal) return Status::InvalidArgument("WriteBalProblem: the problem is not a BAL problem");
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::IoError(path + ": cannot open for writing");
  std::fprintf(f, "%zu %zu %zu\n", p.cameras.size(), p.points.size(), p.observations.size());
  for (const Observation& o : p.observations) {
    std::fprintf(f, "%d %d %.17g %.17g\n", o.camera, o.point, o.uv.x(), o.uv.y());
  }
  for (const Camera& c : p.cameras) {
    const Eigen::Vector3d aa = AngleAxisFromQuaternion(c.q_c_w);
    const double v[9] = {aa.x(),      aa.y(),          aa.z(),          c.t_c_w.x(),    c.t_c_w.y(),
                         c.t_c_w.z(), c.intrinsics[0], c.intrinsics[1], c.intrinsics[2]};
    for (double x : v) std::fprintf(f, "%.17g\n", x);
  }
  for (const Point& pt : p.points) std::fprintf(f, "%.17g\n%.17g\n%.17g\n", pt.p_w.x(), pt.p_w.y(), pt.p_w.z());
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) return Status::IoError(path + ": write failed");
  return Status::Ok();
}

}  // namespace attslam::kernels::ba
