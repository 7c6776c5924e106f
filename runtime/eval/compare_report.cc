#include "runtime/eval/compare_report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

namespace attslam::eval {

namespace {

// v with `decimals` digits after the point; "+" before a positive value when `sign`.
std::string Fixed(double v, int decimals, bool sign = false) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), sign ? "%+.*f" : "%.*f", decimals, v);
  return buf;
}

// Markdown cells: "n/a" for a missing value.
std::string Cell(const std::optional<double>& v, int decimals) {
  return v ? Fixed(*v, decimals) : "n/a";
}

// A fraction as a percentage.
std::string PercentCell(const std::optional<double>& v, bool sign) {
  return v ? Fixed(100.0 * *v, 1, sign) + " %" : "n/a";
}

// Keyframes and resets are counts; their median of an even number of runs can end in .5.
std::string CountCell(const std::optional<double>& v) {
  if (!v) return "n/a";
  return Fixed(*v, *v == std::floor(*v) ? 0 : 1);
}

std::string AteCell(const Spread& s) {
  if (!s.median) return "n/a";
  return Fixed(*s.median, 4) + " [" + Fixed(*s.min, 4) + ", " + Fixed(*s.max, 4) + "]";
}

// A name inside a Markdown table: '|' would end the cell.
std::string MdText(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

// RFC 4180: a field with a comma, quote or line break is quoted, its quotes doubled.
std::string CsvText(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

// Nine significant digits: every value of the table to well below its noise, and short lines.
std::string CsvNumber(const std::optional<double>& v) {
  if (!v) return "";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", *v);
  return buf;
}

std::string MdRow(const CompareRow& r) {
  std::string line = "| " + MdText(r.sequence) + " | " + MdText(r.config.source) + " | " + MdText(r.config.entropy);
  const std::string cells[] = {
      AteCell(r.ate_rmse_m),
      AteCell(r.ate_mean_m),
      Cell(r.mean_tracking_ms.median, 2),
      PercentCell(r.p_i, true),
      CountCell(r.keyframes.median),
      Cell(r.beta.median, 4),
      Cell(r.gamma_log2, 4),
      Cell(r.gamma_log10, 4),
      PercentCell(r.tracked_ratio.median, false),
      CountCell(r.resets.median),
      std::to_string(r.failed) + "/" + std::to_string(r.runs),
  };
  for (const std::string& c : cells) line += " | " + c;
  return line + " |\n";
}

std::string CsvRow(const CompareRow& r) {
  std::string line = CsvText(r.sequence) + "," + CsvText(r.config.source) + "," + CsvText(r.config.entropy) + "," +
                     std::to_string(r.runs) + "," + std::to_string(r.failed);
  const std::optional<double> values[] = {
      r.ate_rmse_m.median,
      r.ate_rmse_m.min,
      r.ate_rmse_m.max,
      r.ate_mean_m.median,
      r.ate_mean_m.min,
      r.ate_mean_m.max,
      r.mean_tracking_ms.median,
      r.p_i,
      r.keyframes.median,
      r.beta.median,
      r.gamma_log2,
      r.gamma_log10,
      r.tracked_ratio.median,
      r.resets.median,
  };
  for (const std::optional<double>& v : values) line += "," + CsvNumber(v);
  return line + "\n";
}

nlohmann::json JsonNumber(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

nlohmann::json JsonSpread(const Spread& s) {
  return {{"median", JsonNumber(s.median)}, {"min", JsonNumber(s.min)}, {"max", JsonNumber(s.max)}, {"count", s.count}};
}

nlohmann::json JsonRow(const CompareRow& r) {
  return {{"sequence", r.sequence},
          {"source", r.config.source},
          {"entropy", r.config.entropy},
          {"runs", r.runs},
          {"failed", r.failed},
          {"ate_rmse_m", JsonSpread(r.ate_rmse_m)},
          {"ate_mean_m", JsonSpread(r.ate_mean_m)},
          {"mean_tracking_ms", JsonSpread(r.mean_tracking_ms)},
          {"p_i", JsonNumber(r.p_i)},
          {"keyframes", JsonSpread(r.keyframes)},
          {"beta", JsonSpread(r.beta)},
          {"gamma_log2", JsonNumber(r.gamma_log2)},
          {"gamma_log10", JsonNumber(r.gamma_log10)},
          {"tracked_ratio", JsonSpread(r.tracked_ratio)},
          {"resets", JsonSpread(r.resets)}};
}

// One line of a failed run's stderr tail for the Markdown: its lines joined with " / ".
std::string OneLine(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (!out.empty()) out += " / ";
    out += line;
  }
  return out;
}

// A number at `key` of `j`: empty when absent or null, an error when it is something else.
Result<std::optional<double>> OptionalNumber(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return std::optional<double>();
  if (!j[key].is_number()) return Status::ParseError(where + ": '" + key + "' is not a number");
  return std::optional<double>(j[key].get<double>());
}

Result<double> RequiredNumber(const nlohmann::json& j, const char* key, const std::string& where) {
  Result<std::optional<double>> v = OptionalNumber(j, key, where);
  if (!v.ok()) return v.status();
  if (!*v) return Status::ParseError(where + ": missing '" + key + "'");
  return **v;
}

}  // namespace

std::string CompareMarkdown(const CompareHeader& header, const CompareTable& table) {
  std::string md = "# attslam compare\n\n";
  md += "- attslam " + header.version + " (the version `attslam --version` prints; the build records no commit)\n";
  md += "- CPU: " + header.cpu_model + "\n";
  md += "- `attslam run --threads " + std::to_string(header.threads) + "`, " + std::to_string(header.runs) +
        (header.runs == 1 ? " run" : " runs") + " per configuration, " +
        (header.max_frames < 0 ? std::string("every frame")
                               : "the first " + std::to_string(header.max_frames) + " frames") +
        (header.saliency_floor ? ", --saliency-floor " + CsvNumber(header.saliency_floor) : std::string()) + "\n\n";
  md +=
      "Medians over the runs that finished; ATE (Sim(3), metres) as median [min, max]. Tracking time is the mean\n"
      "per frame (total / frames). P_i = (T_ref - T) / T_ref and gamma = log(beta_ref / beta) compare a row with\n"
      "the baseline of its sequence: `none`/`off` when it was run, else `none` with the row's entropy mode. The\n"
      "paper's gamma formula says log2, its table's numbers are log10: both are given. The average rows are the\n"
      "mean over the sequences, n/a when a sequence has no value.\n\n";
  md +=
      "| sequence | source | entropy | ATE RMSE (m) | ATE mean (m) | tracking (ms/frame) | P_i | keyframes | beta | "
      "gamma (log2) | gamma (log10) | tracked | resets | failed |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const CompareRow& r : table.rows) md += MdRow(r);
  for (const CompareRow& r : table.averages) md += MdRow(r);
  bool any_failed = false;
  for (const RunRecord& r : table.runs) {
    if (r.ok) continue;
    if (!any_failed) md += "\n## Failed runs\n\n";
    any_failed = true;
    const CompareConfig& c = table.configs[r.config];
    md += "- " + table.sequences[r.sequence] + " " + c.source + "/" + c.entropy + " run " + std::to_string(r.run) +
          ": exit " + std::to_string(r.exit_code) + ": " + OneLine(r.error) + "\n";
  }
  return md;
}

std::string CompareCsv(const CompareTable& table) {
  std::string csv =
      "sequence,source,entropy,runs,failed,ate_rmse_m_median,ate_rmse_m_min,ate_rmse_m_max,ate_mean_m_median,"
      "ate_mean_m_min,ate_mean_m_max,mean_tracking_ms_median,p_i,keyframes_median,beta_median,gamma_log2,"
      "gamma_log10,tracked_ratio_median,resets_median\n";
  for (const CompareRow& r : table.rows) csv += CsvRow(r);
  for (const CompareRow& r : table.averages) csv += CsvRow(r);
  return csv;
}

std::string CompareJson(const CompareHeader& header, const CompareTable& table) {
  nlohmann::json j;
  j["attslam_version"] = header.version;
  j["cpu_model"] = header.cpu_model;
  j["threads"] = header.threads;
  j["runs_per_config"] = header.runs;
  j["max_frames"] = header.max_frames;
  j["saliency_floor"] = JsonNumber(header.saliency_floor);
  j["rows"] = nlohmann::json::array();
  for (const CompareRow& r : table.rows) j["rows"].push_back(JsonRow(r));
  j["averages"] = nlohmann::json::array();
  for (const CompareRow& r : table.averages) j["averages"].push_back(JsonRow(r));
  j["runs"] = nlohmann::json::array();
  for (const RunRecord& r : table.runs) {
    const CompareConfig& c = table.configs[r.config];
    nlohmann::json run = {{"sequence", table.sequences[r.sequence]},
                          {"source", c.source},
                          {"entropy", c.entropy},
                          {"run", r.run},
                          {"ok", r.ok},
                          {"exit_code", r.exit_code},
                          {"wall_s", r.wall_s},
                          {"error", r.error}};
    if (r.ok) {
      const RunMetrics& m = r.metrics;
      run["ate_rmse_m"] = JsonNumber(m.ate_rmse_m);
      run["ate_mean_m"] = JsonNumber(m.ate_mean_m);
      run["mean_tracking_ms"] = m.mean_tracking_ms;
      run["keyframes"] = m.keyframes;
      run["tracked_ratio"] = m.tracked_ratio;
      run["resets"] = m.resets;
      run["beta"] = JsonNumber(m.beta);
    }
    j["runs"].push_back(std::move(run));
  }
  return j.dump(2) + "\n";
}

Result<RunMetrics> ParseRunStats(std::string_view json_text, std::string_view path) {
  const std::string where(path);
  const nlohmann::json j = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return Status::ParseError(where + ": not a JSON object");
  RunMetrics m;
  if (!j.contains("tracking_time_ms") || !j["tracking_time_ms"].is_object()) {
    return Status::ParseError(where + ": missing 'tracking_time_ms'");
  }
  ATTSLAM_ASSIGN_OR_RETURN(m.mean_tracking_ms,
                           RequiredNumber(j["tracking_time_ms"], "mean", where + ": tracking_time_ms"));
  ATTSLAM_ASSIGN_OR_RETURN(m.keyframes, RequiredNumber(j, "keyframes", where));
  ATTSLAM_ASSIGN_OR_RETURN(m.tracked_ratio, RequiredNumber(j, "tracked_ratio_after_init", where));
  ATTSLAM_ASSIGN_OR_RETURN(m.resets, RequiredNumber(j, "resets", where));
  // "ate" is absent without ground truth and {"error": ...} when the evaluation failed: no ATE either way.
  if (j.contains("ate")) {
    ATTSLAM_ASSIGN_OR_RETURN(m.ate_rmse_m, OptionalNumber(j["ate"], "rmse_m", where + ": ate"));
    ATTSLAM_ASSIGN_OR_RETURN(m.ate_mean_m, OptionalNumber(j["ate"], "mean_m", where + ": ate"));
  }
  // Written by the entropy-keyframe runs; a run without it (or with null) has no beta.
  if (j.contains("entropy")) {
    ATTSLAM_ASSIGN_OR_RETURN(m.beta, OptionalNumber(j["entropy"], "beta", where + ": entropy"));
  }
  return m;
}

std::string CpuModelName(std::string_view cpuinfo_text) {
  std::string model, hardware;
  std::istringstream in{std::string(cpuinfo_text)};
  for (std::string line; std::getline(in, line);) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    std::string value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    value.erase(value.find_last_not_of(" \t\r") + 1);
    if (value.empty()) continue;
    if (key == "model name") return value;                        // x86, and arm64 kernels that know the core
    if (key == "Model" && model.empty()) model = value;           // a Raspberry Pi's board
    if (key == "Hardware" && hardware.empty()) hardware = value;  // older ARM kernels' SoC
  }
  if (!model.empty()) return model;
  return hardware.empty() ? "unknown" : hardware;
}

}  // namespace attslam::eval
