#include "runtime/slam/entropy_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <unordered_map>

namespace attslam::slam {

std::string OptionalField(const std::optional<double>& v) {
  if (!v) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", *v);
  return buf;
}

std::vector<KeyFrameEntropy> KeyFrameEntropies(const std::vector<tracking::FrameResult>& frames,
                                               const std::vector<mapping::KeyFrameRecord>& keyframes) {
  // A frame becomes at most one keyframe, so the frame index finds the solve a keyframe was made from.
  std::unordered_map<std::int64_t, const tracking::FrameResult*> by_index;
  for (const tracking::FrameResult& f : frames) {
    if (f.keyframe) by_index[f.index] = &f;
  }
  std::vector<KeyFrameEntropy> rows;
  rows.reserve(keyframes.size());
  for (const mapping::KeyFrameRecord& kf : keyframes) {
    KeyFrameEntropy row;
    row.id = kf.id;
    row.frame_index = kf.frame_index;
    row.stamp = kf.stamp;
    const auto it = by_index.find(kf.frame_index);
    if (it != by_index.end()) {
      row.log_det_covariance = it->second->entropy.log_det_covariance;
      row.entropy_nats = it->second->entropy.h;
    }
    rows.push_back(row);
  }
  std::sort(rows.begin(), rows.end(), [](const KeyFrameEntropy& a, const KeyFrameEntropy& b) { return a.id < b.id; });
  return rows;
}

std::string KeyFrameEntropyCsv(const std::vector<KeyFrameEntropy>& rows) {
  std::string s = "keyframe_id,frame_index,timestamp_ns,log_det_covariance,entropy_nats\n";
  for (const KeyFrameEntropy& r : rows) {
    s += std::to_string(r.id) + "," + std::to_string(r.frame_index) + "," + std::to_string(r.stamp) + "," +
         OptionalField(r.log_det_covariance) + "," + OptionalField(r.entropy_nats) + "\n";
  }
  return s;
}

EntropySummary SummarizeEntropy(const EntropyKeyFrameOptions& options,
                                const std::vector<tracking::FrameResult>& frames,
                                const std::vector<KeyFrameEntropy>& rows) {
  EntropySummary s;
  s.options = options;
  for (const tracking::FrameResult& f : frames) {
    if (f.entropy_effect == tracking::EntropyEffect::kVetoed) ++s.vetoed;
    if (f.entropy_effect == tracking::EntropyEffect::kTriggered) ++s.triggered;
  }
  double sum_ln = 0.0;
  for (const KeyFrameEntropy& r : rows) {
    if (!r.log_det_covariance) continue;
    ++s.keyframes_with_covariance;
    sum_ln += *r.log_det_covariance;
  }
  if (s.keyframes_with_covariance > 0) {
    s.beta_log_det_mean = sum_ln / s.keyframes_with_covariance;
    s.beta = -0.5 * *s.beta_log_det_mean / std::numbers::ln10;  // mean -0.5 log10|Sigma| = -0.5 mean ln|Sigma| / ln 10
  }
  return s;
}

}  // namespace attslam::slam
