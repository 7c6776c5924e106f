#include "runtime/report/html_report.h"

#include <optional>
#include <string>

#include "kernels/common/status.h"
#include "runtime/eval/compare_table.h"
#include "runtime/report/report_assets.h"

namespace attslam::report {
namespace {

std::optional<double> NumberAt(const nlohmann::json& j, std::initializer_list<const char*> path) {
  const nlohmann::json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return std::nullopt;
    at = &(*at)[key];
  }
  if (!at->is_number()) return std::nullopt;
  return at->get<double>();
}

nlohmann::json OrNull(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

// JSON inside <script>: "</" would end the element, so it is written "<\/" (the same string to a JSON parser).
std::string ScriptSafe(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (std::size_t i = 0; i < json.size(); ++i) {
    out += json[i];
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') out += '\\';
  }
  return out;
}

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

nlohmann::json ComparisonRows(const std::vector<nlohmann::json>& runs) {
  nlohmann::json rows = nlohmann::json::array();
  std::optional<double> t_ref, beta_ref;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const nlohmann::json& s = runs[i]["stats"];
    const nlohmann::json& m = runs[i]["metrics"];  // eval::ParseRunStats's reading (run_folder.h)
    // The paper's mean tracking time: total / frames, which is stats.json's tracking_time_ms.mean.
    const std::optional<double> mean = NumberAt(m, {"mean_tracking_ms"});
    const std::optional<double> beta = NumberAt(m, {"beta"});
    if (i == 0) {
      t_ref = mean;
      beta_ref = beta;
    }
    rows.push_back({{"label", runs[i]["label"]},
                    {"frames", static_cast<long long>(NumberAt(s, {"frames"}).value_or(0))},
                    {"mean_ms", OrNull(mean)},
                    {"median_ms", OrNull(NumberAt(s, {"tracking_time_ms", "median"}))},
                    {"p99_ms", OrNull(NumberAt(s, {"tracking_time_ms", "p99"}))},
                    {"max_ms", OrNull(NumberAt(s, {"tracking_time_ms", "max"}))},
                    {"p_i", OrNull(eval::SpeedGain(t_ref, mean))},
                    {"ate_rmse_m", OrNull(NumberAt(m, {"ate_rmse_m"}))},
                    {"keyframes", static_cast<long long>(NumberAt(m, {"keyframes"}).value_or(0))},
                    {"tracked_ratio", OrNull(NumberAt(m, {"tracked_ratio"}))},
                    {"beta", OrNull(beta)},
                    {"gamma_log10", OrNull(eval::EntropyReductionGain(beta_ref, beta, 10))},
                    {"gamma_log2", OrNull(eval::EntropyReductionGain(beta_ref, beta, 2))}});
  }
  return rows;
}

std::string RenderReportHtml(const std::vector<nlohmann::json>& runs, const std::string& title) {
  ATTSLAM_CHECK(!runs.empty());
  nlohmann::json data;
  data["runs"] = runs;
  data["comparison"] = ComparisonRows(runs);
  std::string subtitle;
  for (const nlohmann::json& r : runs) {
    subtitle += (subtitle.empty() ? "" : "; ") + r["label"].get<std::string>() + ": " + r["dir"].get<std::string>();
  }
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  // Nothing but what the page holds: no network, no file, no frame.
  html +=
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
      "style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n";
  html += "<title>" + HtmlEscape(title) + "</title>\n<style>\n" + std::string(kReportCss) + "</style>\n</head>\n";
  html += "<body>\n<h1>" + HtmlEscape(title) + "</h1>\n<p class=\"note\">" + HtmlEscape(subtitle) + "</p>\n";
  html += "<noscript><p class=\"error\">The plots are drawn by the page's script: enable JavaScript.</p></noscript>\n";
  html += "<div id=\"report\"></div>\n";
  html += "<script type=\"application/json\" id=\"report-data\">" + ScriptSafe(data.dump()) + "</script>\n";
  html += "<script>\n" + std::string(kReportJs) + "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace attslam::report
