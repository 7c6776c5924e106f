// The files of `attslam compare` (compare_table.h holds the numbers), and the reading of a run's stats.json.
//
//   compare.md    a header (version, CPU, threads, runs), the table (rows, then the averages rows), the failed runs
//   compare.csv   one line per row, full precision, an empty field for a missing value; the averages rows have
//                 sequence "average"
//   compare.json  the header, the rows with median/min/max/count of every column, and every run as it ran
// In the Markdown, ATE is "median [min, max]" in metres, P_i and the tracked ratio are percentages, and a missing
// value is "n/a"; the CSV and JSON keep fractions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "kernels/common/status.h"
#include "runtime/eval/compare_table.h"

namespace attslam::eval {

// What the table was made with, for its header.
struct CompareHeader {
  std::string version;                   // the attslam version string (`attslam --version`)
  std::string cpu_model;                 // /proc/cpuinfo's "model name"
  int threads = 1;                       // `attslam run --threads`
  int runs = 1;                          // per configuration
  std::int64_t max_frames = -1;          // < 0: every frame
  std::optional<double> saliency_floor;  // when set on the command line
};

std::string CompareMarkdown(const CompareHeader& header, const CompareTable& table);
std::string CompareCsv(const CompareTable& table);
std::string CompareJson(const CompareHeader& header, const CompareTable& table);

// The metrics of one run from the text of its stats.json (runtime/slam/run.cc writes it): tracking_time_ms.mean,
// keyframes, tracked_ratio_after_init and resets are required; ate.rmse_m / ate.mean_m and entropy.beta are read
// when present (a missing key or null: no value). `path` only names the file in errors.
Result<RunMetrics> ParseRunStats(std::string_view json_text, std::string_view path);

// The first "model name" of a /proc/cpuinfo text (x86, arm64), else its "Model" (a Raspberry Pi's board), else
// its "Hardware" (older ARM kernels), else "unknown".
std::string CpuModelName(std::string_view cpuinfo_text);

}  // namespace attslam::eval
