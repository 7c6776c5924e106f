// The side-by-side table of `attslam compare`: Attention-SLAM configurations beside the ORB-SLAM baseline, one row
// per (sequence, saliency source, entropy mode), as in the tables of Li et al., "Attention-SLAM" (2020).
//
// Each configuration is run N times. A row summarises the runs that finished (a failed run is counted, never
// averaged in):
//   ATE RMSE, ATE mean, mean tracking time, keyframes, beta, tracked ratio, resets   median of N (min and max kept)
//   P_i     = (T_ref - T) / T_ref         T the median mean tracking time (total / frames, the paper's definition)
//   gamma   = log(beta_ref / beta)        in log2 (the paper's formula) and log10 (what its table's numbers are:
//                                         MH01 26.0373 / 19.4524 -> 0.1266 = log10); undefined unless the ratio is
//                                         positive and finite
// The reference is the baseline of the same sequence: source `none` with entropy `off` when that configuration is
// in the comparison, else source `none` with the row's own entropy mode, else there is none (P_i, gamma empty).
// The reference row itself has P_i = 0 and gamma = 0.
//
// The averages rows, one per configuration, are the paper's last row: each column's mean over the sequences. A
// column is averaged only when every sequence has a value for it, so that an average never compares a different
// set of sequences than its neighbour's (a configuration that failed on the hardest sequence would otherwise look
// best); the failed-runs column shows why a value is missing.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace attslam::eval {

// A saliency source (the canonical text of saliency::SaliencySpec) and an entropy-keyframe mode.
struct CompareConfig {
  std::string source;   // "none", "salnavnet", "centre", "maps:DIR", ...
  std::string entropy;  // "off", "veto", "trigger", "both"
  bool operator==(const CompareConfig&) const = default;
};

// What one run's stats.json says (compare_report.h reads it).
struct RunMetrics {
  std::optional<double> ate_rmse_m;  // only with ground truth and a map of at least 3 tracked frames
  std::optional<double> ate_mean_m;
  double mean_tracking_ms = 0;  // total tracking time / frames
  double keyframes = 0;
  double tracked_ratio = 0;  // tracked frames / frames after initialisation
  double resets = 0;
  std::optional<double> beta;  // entropy reduction; empty when the run does not report one
};

// One run of one configuration: its metrics, or why it failed.
struct RunRecord {
  std::size_t sequence = 0;  // index into CompareTable::sequences
  std::size_t config = 0;    // index into CompareTable::configs
  int run = 0;               // 0-based
  bool ok = false;
  int exit_code = 0;   // the child's exit code; 128 + signal when a signal ended it
  std::string error;   // a failed run: the tail of its stderr, or what was wrong with its stats.json
  double wall_s = 0;   // how long the child ran
  RunMetrics metrics;  // ok runs only
};

// Median (the mean of the two middle values for an even count), min and max; all empty without values.
struct Spread {
  std::optional<double> median, min, max;
  int count = 0;
};
Spread Summarize(std::vector<double> values);

struct CompareRow {
  std::string sequence;  // the sequence's label, or "average"
  CompareConfig config;
  int runs = 0;    // runs started
  int failed = 0;  // of them, the runs that failed
  Spread ate_rmse_m, ate_mean_m, mean_tracking_ms, keyframes, beta, tracked_ratio, resets;
  std::optional<double> p_i;          // (T_ref - T) / T_ref, a fraction
  std::optional<double> gamma_log2;   // log2(beta_ref / beta)
  std::optional<double> gamma_log10;  // log10(beta_ref / beta)
};

struct CompareTable {
  std::vector<std::string> sequences;  // labels, in the order given
  std::vector<CompareConfig> configs;  // in the order given
  std::vector<RunRecord> runs;         // in the order they ran
  std::vector<CompareRow> rows;        // sequence-major: rows[s * configs.size() + c]
  std::vector<CompareRow> averages;    // one per configuration, sequence "average"
};

// The index of the configuration that `config` is compared against (see the top of this file), or nullopt.
std::optional<std::size_t> ReferenceConfig(const std::vector<CompareConfig>& configs, std::size_t config);

// (t_ref - t) / t_ref; empty unless both are present and t_ref > 0.
std::optional<double> SpeedGain(std::optional<double> t_ref, std::optional<double> t);

// log_base(beta_ref / beta) for base 2 or 10; empty unless both are present and the ratio is positive and finite.
std::optional<double> EntropyReductionGain(std::optional<double> beta_ref, std::optional<double> beta, double base);

// The rows and the averages of `table.runs` over `table.sequences` x `table.configs` (fills rows and averages).
void BuildCompareRows(CompareTable& table);

// The order the runs are made in: round k (k = 0..runs-1) runs, for every sequence in turn, all its configurations
// starting the rotation at configuration k mod C: (k, k+1, ..., C-1, 0, ..., k-1). Each configuration thus runs
// early in one round and late in another, so that slow drift of the machine (heat, other load) falls on every
// configuration alike instead of on whichever always runs last; and a configuration runs next to its baseline on
// the same sequence, within one round, so that the two see the same machine.
struct ScheduledRun {
  std::size_t sequence = 0;
  std::size_t config = 0;
  int run = 0;
  bool operator==(const ScheduledRun&) const = default;
};
std::vector<ScheduledRun> CompareSchedule(std::size_t sequences, std::size_t configs, int runs);

}  // namespace attslam::eval
