// The entropy outputs of a run (Attention-SLAM, Li et al. 2020, section III-C): per keyframe, the uncertainty of
// the motion that led to it, and the run's entropy reduction beta, from which `attslam compare` forms
// gamma = log(beta_baseline / beta_attention).
//
// A keyframe's covariance is that of its own frame's pose-only solve (tracking/entropy_criterion.h): the
// uncertainty of xi_k:k+1, the motion from the previous keyframe k, given the map around k. Keyframe 1 of a map
// is its origin (identity, the gauge) and has none; keyframe 2 has that of a pose-only solve against the initial
// map. Every keyframe mapping received counts, culled ones included: culling happens later and does not change
// how certain the motion was when the keyframe was made.
//
// beta. The paper: "beta = (sum over consecutive keyframe pairs of the determinant of Sigma) / n". Its table's
// values, 7.7 to 26.0, cannot be determinants of a 6x6 pose covariance (|Sigma| ~ 1e-42 here). The reading used:
//   beta = mean over keyframes with a covariance of  -0.5 log10 |Sigma|      (kBetaReading)
// the log-determinant term of the entropy H, in decimal digits (hartleys), sign flipped so that it is positive.
// Of the readings measured on our runs (-H, -H / ln 2, -H / ln 10, -ln|Sigma|, -0.5 ln|Sigma|, -log10|Sigma|,
// per-dof forms) the ones in the paper's range were -H / ln 10, -ln|Sigma| / 6 and -0.5 log10|Sigma|; the last is
// taken because it is proportional to the mean log-determinant, so gamma = log(beta_base / beta_att) is the same
// whatever base or factor beta is written in, and no constant of the Gaussian entropy enters the ratio.
// Larger beta = more certain keyframe motions; weights w < 1 scale the information down, so an Attention-SLAM run
// tends to a smaller beta than the baseline's (gamma > 0, as in the paper's table). It is scale dependent, as every
// monocular entropy is: ln|Sigma| carries 6 ln s for a map scale s.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runtime/core/options.h"
#include "runtime/mapping/local_mapper.h"
#include "runtime/tracking/tracker.h"

namespace attslam::slam {

inline constexpr const char* kBetaReading =
    "mean over keyframes of -0.5 log10|Sigma| (Sigma: the 6x6 covariance of the keyframe's pose-only solve)";

struct KeyFrameEntropy {
  map::KeyFrameId id = map::kNoId;
  std::int64_t frame_index = 0;
  TimestampNs stamp = 0;
  std::optional<double> log_det_covariance;  // ln |Sigma|
  std::optional<double> entropy_nats;        // H
};

// One row per keyframe in `keyframes` (by id, i.e. in the order they were made), with the entropy of the frame
// it was made from (frames[].entropy, matched by frame index).
std::vector<KeyFrameEntropy> KeyFrameEntropies(const std::vector<tracking::FrameResult>& frames,
                                               const std::vector<mapping::KeyFrameRecord>& keyframes);

// OUT/keyframe_entropy.csv: keyframe_id,frame_index,timestamp_ns,log_det_covariance,entropy_nats; an empty field
// where the keyframe has no covariance.
std::string KeyFrameEntropyCsv(const std::vector<KeyFrameEntropy>& rows);

struct EntropySummary {
  EntropyKeyFrameOptions options;
  int vetoed = 0;     // keyframes ORB-SLAM's rules would have inserted, blocked by alpha > threshold
  int triggered = 0;  // keyframes added by alpha < threshold
  int keyframes_with_covariance = 0;
  std::optional<double> beta;                // kBetaReading; empty without a keyframe with covariance
  std::optional<double> beta_log_det_mean;   // mean ln |Sigma| over the same keyframes
};

EntropySummary SummarizeEntropy(const EntropyKeyFrameOptions& options,
                                const std::vector<tracking::FrameResult>& frames,
                                const std::vector<KeyFrameEntropy>& rows);

// "%.6f", or "" when empty: the frames.csv / keyframe_entropy.csv form of an optional value.
std::string OptionalField(const std::optional<double>& v);

}  // namespace attslam::slam
