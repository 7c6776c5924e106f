// `attslam report`: one self-contained HTML page for one or more runs (run_folder.h reads them).
//
// The page holds its data (a JSON script element), its style and its script (report.js, ours, embedded at build
// time), and nothing else: no network access, no file beside it. A Content-Security-Policy forbids any other
// source, so a plot that tried to load something would fail visibly (the browser test looks for such errors).
//
// Sections: the runs' summary and, given two or more, the paper's comparison table (mean tracking time = total /
// frames, P_i = (T_ref - T) / T_ref against the first run, ATE, keyframes, beta and gamma in log10 and log2);
// trajectory top view against ground truth; ATE over time; tracking time per stage over frames (stacked);
// tracking-time histogram and CDF with p50/p90/p99/max; keyframes and map points over time; realtime replay
// latency and drops; saliency overlays of a few keyframes.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace attslam::report {

// The comparison rows (the first run is the reference) as they appear in the table, for the page and for tests.
nlohmann::json ComparisonRows(const std::vector<nlohmann::json>& runs);

// The page for `runs` (ReadRunFolder's output, in order; at least one).
std::string RenderReportHtml(const std::vector<nlohmann::json>& runs, const std::string& title);

}  // namespace attslam::report
