#include "runtime/report/run_folder.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "runtime/eval/compare_report.h"
#include "runtime/io/text_file.h"
#include "runtime/slam/run.h"

namespace attslam::report {
namespace {

namespace fs = std::filesystem;

// Four decimals are enough for a plot and keep the page small (nlohmann prints the shortest round trip).
double Rounded(double v) {
  return std::round(v * 1e4) / 1e4;
}

// The columns of a CSV file by header name; each row's fields as numbers (null when empty), or as text for the
// columns named in `text`.
class CsvColumns {
 public:
  static Result<CsvColumns> Read(const fs::path& path, const std::vector<std::string>& wanted,
                                 const std::vector<std::string>& text = {}) {
    Result<io::TextFile> file = io::TextFile::Read(path);
    if (!file.ok()) return file.status();
    const std::vector<io::TextLine>& lines = file->lines();
    if (lines.empty()) return file->Error("empty: expected a header line naming the columns");
    const std::vector<std::string_view> header = io::SplitOn(lines[0].text, ',');
    CsvColumns c;
    for (const std::string& name : wanted) {
      std::optional<std::size_t> at;
      for (std::size_t i = 0; i < header.size(); ++i) {
        if (header[i] == name) at = i;
      }
      if (!at) return file->ErrorAt(lines[0].number, "no column '" + name + "' in the header");
      c.index_.push_back(*at);
      c.columns_.push_back(nlohmann::json::array());
    }
    for (std::size_t r = 1; r < lines.size(); ++r) {
      if (io::Trim(lines[r].text).empty()) continue;
      const std::vector<std::string_view> fields = io::SplitOn(lines[r].text, ',');
      if (fields.size() != header.size()) {
        return file->ErrorAt(lines[r].number, "expected " + std::to_string(header.size()) +
                                                  " fields as in the header, got " + std::to_string(fields.size()));
      }
      for (std::size_t k = 0; k < wanted.size(); ++k) {
        const std::string_view f = fields[c.index_[k]];
        if (std::find(text.begin(), text.end(), wanted[k]) != text.end()) {
          c.columns_[k].push_back(std::string(f));
          continue;
        }
        if (f.empty()) {
          c.columns_[k].push_back(nullptr);
          continue;
        }
        const std::optional<double> v = io::ParseDouble(f);
        if (!v || !std::isfinite(*v)) {
          return file->ErrorAt(lines[r].number,
                               "column '" + wanted[k] + "': expected a number, got '" + std::string(f) + "'");
        }
        c.columns_[k].push_back(*v);
      }
    }
    return c;
  }
  nlohmann::json& column(std::size_t k) { return columns_[k]; }

 private:
  std::vector<std::size_t> index_;
  std::vector<nlohmann::json> columns_;
};

// Nanosecond stamps as seconds from `t0_ns`, in place.
void ToSecondsFrom(nlohmann::json& column, double t0_ns) {
  for (nlohmann::json& v : column) {
    if (!v.is_null()) v = Rounded((v.get<double>() - t0_ns) * 1e-9);
  }
}

void RoundAll(nlohmann::json& column) {
  for (nlohmann::json& v : column) {
    if (v.is_number()) v = Rounded(v.get<double>());
  }
}

// The page's object of columns: "timestamp_ns" as "t_s" (seconds from t0_ns), every other number rounded, text
// as it is.
nlohmann::json ColumnsJson(const std::vector<std::string>& names, double t0_ns, CsvColumns* columns) {
  nlohmann::json out;
  for (std::size_t k = 0; k < names.size(); ++k) {
    nlohmann::json& column = columns->column(k);
    if (names[k] == "timestamp_ns") {
      ToSecondsFrom(column, t0_ns);
      out["t_s"] = std::move(column);
    } else {
      RoundAll(column);  // text columns hold no numbers: left as they are
      out[names[k]] = std::move(column);
    }
  }
  return out;
}

}  // namespace

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

Result<nlohmann::json> ReadRunFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return Status::NotFound(dir.string() + " is not a folder (expected the OUT folder of an `attslam run`)");
  }
  const fs::path stats_path = dir / "stats.json";
  if (!fs::exists(stats_path, ec)) {
    return Status::NotFound(dir.string() + " is not a run folder: it has no stats.json (`attslam run --out " +
                            dir.string() + "` writes it last, so a run stopped by a kill has none)");
  }
  Result<std::string> text = io::ReadFileBytes(stats_path);
  if (!text.ok()) return text.status();
  nlohmann::json stats = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (stats.is_discarded() || !stats.is_object()) {
    return Status::ParseErrorAt(stats_path.string(), 0, "not a JSON object (expected the stats.json of a run)");
  }
  if (!stats.contains("format_version")) {
    return Status::InvalidArgument(
        stats_path.string() + ": no \"format_version\": written by an attslam older than the run format " +
        std::to_string(slam::kRunFormatVersion) + " that `attslam report` reads; run the sequence again");
  }
  if (stats.value("format", std::string()) != slam::kRunFormat || !stats["format_version"].is_number_integer()) {
    return Status::InvalidArgument(stats_path.string() + ": expected \"format\": \"" + slam::kRunFormat +
                                   "\" and an integer \"format_version\"");
  }
  const int version = stats["format_version"].get<int>();
  if (version != slam::kRunFormatVersion) {
    return Status::InvalidArgument(
        stats_path.string() + ": run format version " + std::to_string(version) + ", this attslam reads version " +
        std::to_string(slam::kRunFormatVersion) +
        (version < slam::kRunFormatVersion ? " (run the sequence again)" : " (a newer attslam wrote it)"));
  }
  // The figures of the comparison table, read as `attslam compare` reads them.
  Result<eval::RunMetrics> metrics = eval::ParseRunStats(*text, stats_path.string());
  if (!metrics.ok()) return metrics.status();
  if (!stats.contains("frames")) {
    return Status::ParseErrorAt(stats_path.string(), 0, "no \"frames\" (expected a run's stats)");
  }

  nlohmann::json run;
  run["dir"] = dir.string();
  const auto or_null = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  run["metrics"] = {{"mean_tracking_ms", metrics->mean_tracking_ms},
                    {"keyframes", metrics->keyframes},
                    {"tracked_ratio", metrics->tracked_ratio},
                    {"ate_rmse_m", or_null(metrics->ate_rmse_m)},
                    {"beta", or_null(metrics->beta)}};
  const std::string source =
      stats.contains("saliency") ? stats["saliency"].value("source", std::string("none")) : std::string("none");
  fs::path name = dir.lexically_normal().filename();
  if (name.empty()) name = dir.lexically_normal().parent_path().filename();
  run["label"] = name.string() + " (saliency " + source + ")";

  static const std::vector<std::string> kFrameColumns = {
      "index",          "timestamp_ns", "state",         "tracked",    "keyframe",    "orb_ms",
      "matching_ms",    "pose_ms",      "keyframe_ms",   "mapping_ms", "saliency_ms", "total_ms",
      "dropped_before", "latency_ms",   "map_keyframes", "map_points"};
  Result<CsvColumns> frames = CsvColumns::Read(dir / "frames.csv", kFrameColumns, {"state"});
  if (!frames.ok()) return frames.status().WithContext("reading the run " + dir.string());
  const nlohmann::json& stamps = frames->column(1);
  const double t0_ns = stamps.empty() || stamps[0].is_null() ? 0.0 : stamps[0].get<double>();
  nlohmann::json f = ColumnsJson(kFrameColumns, t0_ns, &*frames);
  run["frames"] = std::move(f);

  static const std::vector<std::string> kAteColumns = {"timestamp_ns", "gt_x",  "gt_y",  "gt_z",
                                                       "est_x",        "est_y", "est_z", "error_m"};
  Result<CsvColumns> ate = CsvColumns::Read(dir / "ate.csv", kAteColumns);
  if (!ate.ok()) return ate.status().WithContext("reading the run " + dir.string());
  run["ate"] = ColumnsJson(kAteColumns, t0_ns, &*ate);

  nlohmann::json overlays = nlohmann::json::array();
  if (stats.contains("saliency") && stats["saliency"].contains("keyframe_overlays")) {
    for (const nlohmann::json& o : stats["saliency"]["keyframe_overlays"]) {
      if (!o.is_object() || !o.contains("file") || !o["file"].is_string() || !o.contains("frame")) {
        return Status::ParseErrorAt(stats_path.string(), 0,
                                    "saliency.keyframe_overlays: expected objects with \"frame\" and \"file\"");
      }
      const fs::path file = dir / o["file"].get<std::string>();
      Result<std::string> jpeg = io::ReadFileBytes(file);
      if (!jpeg.ok()) return jpeg.status().WithContext("a saliency overlay listed in " + stats_path.string());
      if (jpeg->size() < 3 || static_cast<unsigned char>((*jpeg)[0]) != 0xFF ||
          static_cast<unsigned char>((*jpeg)[1]) != 0xD8) {
        return Status::ParseErrorAt(file.string(), 0, "not a JPEG file (a saliency overlay of the run)");
      }
      overlays.push_back({{"frame", o["frame"]}, {"src", "data:image/jpeg;base64," + Base64(*jpeg)}});
    }
  }
  run["overlays"] = std::move(overlays);
  run["stats"] = std::move(stats);
  return run;
}

}  // namespace attslam::report
