// `attslam report RUN_DIR [RUN_DIR...] --out report.html`: one self-contained HTML page of one or more runs
// (runtime/report/html_report.h). With two or more, the first is the reference of the comparison table (put the
// baseline, --saliency none, first).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/io/text_file.h"
#include "runtime/report/html_report.h"
#include "runtime/report/run_folder.h"

namespace attslam::cli {

CommandText ReportCommandText() {
  return {"report", "one self-contained HTML page of one or more runs (plots, latency, side-by-side table)",
          "attslam report RUN_DIR [RUN_DIR...] --out report.html [--title TEXT]",
          "Reads the folders `attslam run --out DIR` wrote and writes one HTML file that needs nothing else: no\n"
          "network, no file beside it (a Content-Security-Policy forbids any). It shows the trajectory's top view\n"
          "against ground truth, ATE over time, the tracking time of every frame stacked by stage, its histogram\n"
          "and CDF with p50/p90/p99/max, keyframes and map points over time, realtime latency and drops (runs with\n"
          "--realtime), and a few keyframes' saliency maps (runs with saliency). Given two or more runs, it puts\n"
          "them side by side with the Attention-SLAM paper's table (mean tracking time = total / frames, P_i\n"
          "against the first run, ATE, keyframes, beta and gamma); give the baseline first. A folder that is not a\n"
          "complete run (no stats.json), or a run written by an older attslam, is an error naming the file."};
}

int RunReport(const std::vector<std::string>& argv) {
  const CommandText text = ReportCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  std::vector<std::string> run_dirs;
  std::string out;
  std::string title = "attslam run report";
  app.add_option("RUN_DIR", run_dirs, "a run's output folder (attslam run --out); the first is the reference")
      ->required();
  app.add_option("--out", out, "the HTML file to write")->required();
  app.add_option("--title", title, "the page's title");
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;

  std::vector<nlohmann::json> runs;
  for (const std::string& dir : run_dirs) {
    Result<nlohmann::json> run = report::ReadRunFolder(dir);
    if (!run.ok()) {
      PrintError("report", run.status());
      return kExitFailure;
    }
    runs.push_back(std::move(*run));
  }
  const std::string html = report::RenderReportHtml(runs, title);
  if (Status st = io::WriteFileAtomic(out, html); !st.ok()) {
    PrintError("report", st);
    return kExitFailure;
  }
  std::printf("wrote %s (%zu run%s, %.1f kB)\n", out.c_str(), runs.size(), runs.size() == 1 ? "" : "s",
              static_cast<double>(html.size()) / 1024.0);
  return kExitOk;
}

}  // namespace attslam::cli
