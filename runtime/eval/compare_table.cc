#include "runtime/eval/compare_table.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>

namespace attslam::eval {

namespace {

// The column of a row a getter reads, for the averages.
using SpreadField = Spread CompareRow::*;
using OptionalField = std::optional<double> CompareRow::*;

// The mean of the present values, empty when any of them is missing (see the top of compare_table.h).
std::optional<double> MeanIfAll(const std::vector<const CompareRow*>& rows,
                                const std::function<std::optional<double>(const CompareRow&)>& get) {
  if (rows.empty()) return std::nullopt;
  double sum = 0;
  for (const CompareRow* r : rows) {
    const std::optional<double> v = get(*r);
    if (!v) return std::nullopt;
    sum += *v;
  }
  return sum / static_cast<double>(rows.size());
}

Spread AverageSpread(const std::vector<const CompareRow*>& rows, SpreadField field) {
  Spread s;
  s.median = MeanIfAll(rows, [field](const CompareRow& r) { return (r.*field).median; });
  s.min = MeanIfAll(rows, [field](const CompareRow& r) { return (r.*field).min; });
  s.max = MeanIfAll(rows, [field](const CompareRow& r) { return (r.*field).max; });
  for (const CompareRow* r : rows) s.count += (r->*field).count;
  return s;
}

std::optional<double> AverageOptional(const std::vector<const CompareRow*>& rows, OptionalField field) {
  return MeanIfAll(rows, [field](const CompareRow& r) { return r.*field; });
}

}  // namespace

Spread Summarize(std::vector<double> values) {
  Spread s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  s.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  s.min = values.front();
  s.max = values.back();
  return s;
}

std::optional<std::size_t> ReferenceConfig(const std::vector<CompareConfig>& configs, std::size_t config) {
  assert(config < configs.size());
  const auto find = [&](const CompareConfig& wanted) -> std::optional<std::size_t> {
    const auto it = std::find(configs.begin(), configs.end(), wanted);
    if (it == configs.end()) return std::nullopt;
    return static_cast<std::size_t>(it - configs.begin());
  };
  if (std::optional<std::size_t> base = find({"none", "off"})) return base;
  return find({"none", configs[config].entropy});
}

std::optional<double> SpeedGain(std::optional<double> t_ref, std::optional<double> t) {
  if (!t_ref || !t || !(*t_ref > 0)) return std::nullopt;
  return (*t_ref - *t) / *t_ref;
}

std::optional<double> EntropyReductionGain(std::optional<double> beta_ref, std::optional<double> beta, double base) {
  if (!beta_ref || !beta) return std::nullopt;
  const double ratio = *beta_ref / *beta;
  if (!(ratio > 0) || !std::isfinite(ratio)) return std::nullopt;
  return std::log(ratio) / std::log(base);
}

void BuildCompareRows(CompareTable& table) {
  const std::size_t n_seq = table.sequences.size(), n_cfg = table.configs.size();
  table.rows.assign(n_seq * n_cfg, CompareRow{});
  table.averages.assign(n_cfg, CompareRow{});
  for (std::size_t s = 0; s < n_seq; ++s) {
    for (std::size_t c = 0; c < n_cfg; ++c) {
      CompareRow& row = table.rows[s * n_cfg + c];
      row.sequence = table.sequences[s];
      row.config = table.configs[c];
      std::vector<double> rmse, mean, time, keyframes, beta, tracked, resets;
      for (const RunRecord& r : table.runs) {
        if (r.sequence != s || r.config != c) continue;
        ++row.runs;
        if (!r.ok) {
          ++row.failed;
          continue;
        }
        const RunMetrics& m = r.metrics;
        if (m.ate_rmse_m) rmse.push_back(*m.ate_rmse_m);
        if (m.ate_mean_m) mean.push_back(*m.ate_mean_m);
        if (m.beta) beta.push_back(*m.beta);
        time.push_back(m.mean_tracking_ms);
        keyframes.push_back(m.keyframes);
        tracked.push_back(m.tracked_ratio);
        resets.push_back(m.resets);
      }
      row.ate_rmse_m = Summarize(std::move(rmse));
      row.ate_mean_m = Summarize(std::move(mean));
      row.mean_tracking_ms = Summarize(std::move(time));
      row.keyframes = Summarize(std::move(keyframes));
      row.beta = Summarize(std::move(beta));
      row.tracked_ratio = Summarize(std::move(tracked));
      row.resets = Summarize(std::move(resets));
    }
    // The gains need every row of the sequence summarised first.
    for (std::size_t c = 0; c < n_cfg; ++c) {
      const std::optional<std::size_t> ref = ReferenceConfig(table.configs, c);
      if (!ref) continue;
      CompareRow& row = table.rows[s * n_cfg + c];
      const CompareRow& base = table.rows[s * n_cfg + *ref];
      row.p_i = SpeedGain(base.mean_tracking_ms.median, row.mean_tracking_ms.median);
      row.gamma_log2 = EntropyReductionGain(base.beta.median, row.beta.median, 2.0);
      row.gamma_log10 = EntropyReductionGain(base.beta.median, row.beta.median, 10.0);
    }
  }
  for (std::size_t c = 0; c < n_cfg; ++c) {
    std::vector<const CompareRow*> rows;
    for (std::size_t s = 0; s < n_seq; ++s) rows.push_back(&table.rows[s * n_cfg + c]);
    CompareRow& avg = table.averages[c];
    avg.sequence = "average";
    avg.config = table.configs[c];
    for (const CompareRow* r : rows) {
      avg.runs += r->runs;
      avg.failed += r->failed;
    }
    for (SpreadField f : {&CompareRow::ate_rmse_m, &CompareRow::ate_mean_m, &CompareRow::mean_tracking_ms,
                          &CompareRow::keyframes, &CompareRow::beta, &CompareRow::tracked_ratio, &CompareRow::resets}) {
      avg.*f = AverageSpread(rows, f);
    }
    avg.p_i = AverageOptional(rows, &CompareRow::p_i);
    avg.gamma_log2 = AverageOptional(rows, &CompareRow::gamma_log2);
    avg.gamma_log10 = AverageOptional(rows, &CompareRow::gamma_log10);
  }
}

std::vector<ScheduledRun> CompareSchedule(std::size_t sequences, std::size_t configs, int runs) {
  std::vector<ScheduledRun> order;
  if (configs == 0) return order;
  order.reserve(sequences * configs * static_cast<std::size_t>(std::max(runs, 0)));
  for (int k = 0; k < runs; ++k) {
    const std::size_t start = static_cast<std::size_t>(k) % configs;
    for (std::size_t s = 0; s < sequences; ++s) {
      for (std::size_t i = 0; i < configs; ++i) order.push_back({s, (start + i) % configs, k});
    }
  }
  return order;
}

}  // namespace attslam::eval
