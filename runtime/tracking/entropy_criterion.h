// Attention-SLAM's entropy-ratio keyframe criterion (Li et al. 2020, section III-C), which takes the rule of DVO
// SLAM (Kerl et al., IROS 2013, section IV-C) into a feature-based system:
//
//   H_j   = 0.5 m (1 + ln 2 pi) + 0.5 ln |Sigma_j|,  m = 6       (eval/entropy.h)
//   alpha = H(xi_k:k+j) / H(xi_k:k+1) = H_j / H_{k+1}
//
// Sigma_j is the covariance H^-1 of frame j's last pose-only solve (the local-map refinement, kernels/ba/
// pose_optimizer.h). The map points are fixed in that solve, and around keyframe k they are the points k and its
// neighbours see, so Sigma_j is the uncertainty of the motion xi_k:k+j from keyframe k to frame j given the map.
// H_{k+1} is the entropy of the first frame after k whose solve gave a covariance; at that frame alpha = 1.
//
// Sign. A well-constrained pose has |Sigma| << 1 (hundreds of inliers at 1 px: ln|Sigma| ~ -100), so H is negative,
// and it rises towards 0 as the pose gets less certain. Both entropies being negative, alpha > 0 and
//   alpha > t  <=>  H_j - H_{k+1} < (1 - t) |H_{k+1}|
// With t = 0.9: alpha > 0.9 means the entropy has risen by less than 10 % of |H_{k+1}| since the first step after
// keyframe k. Frame j is still about as well constrained by k's map as k+1 was (alpha > 1: even better), so a
// keyframe there adds little: the paper's veto. alpha < 0.9 means the map around k constrains frame j markedly
// worse, DVO SLAM's cue that a new keyframe is due: the trigger. alpha < 0 (H_j > 0) is the extreme of that.
// When H_{k+1} >= 0 (a first step with almost no constraint) the ratio's direction flips and means nothing: no
// alpha, and the criterion abstains, as it does for frames without a covariance and before the first k+1.
//
// Caveat of monocular SLAM: ln|Sigma| carries 6 ln s for a map scale s (the three translation variances scale by
// s^2), so H, and the margin (1 - t) |H_{k+1}|, depend on the scale the initialisation chose.
#pragma once

#include <cstdint>
#include <optional>

#include "kernels/ba/pose_optimizer.h"
#include "runtime/core/options.h"
#include "runtime/tracking/keyframe_decision.h"

namespace attslam::tracking {

// A tracked frame's pose entropy; each value empty when not computed.
struct FrameEntropy {
  std::optional<double> log_det_covariance;  // ln |Sigma_j|
  std::optional<double> h;                   // H_j, nats
  std::optional<double> alpha;               // H_j / H_{k+1}
};

enum class EntropyEffect { kNone, kVetoed, kTriggered };

// The criterion applied to ORB-SLAM's verdict `orb` (keyframe_decision.h), pure:
//   veto     kInsert and alpha > threshold -> kNo (effect kVetoed). kWantedButMappingBusy and alpha > threshold ->
//            kNo without an effect: no keyframe is wanted, so local BA is not interrupted for one, and nothing was
//            blocked on this frame (a busy mapper takes none).
//   trigger  kNo, alpha < threshold and `may_insert` (KeyFrameDecision::MayInsert: mapping accepts keyframes and
//            the frame is not in ORB-SLAM's no-keyframe window after a recovery) -> kInsert (effect kTriggered).
// alpha == threshold does neither; without alpha, or with mode off, `orb` is returned unchanged.
KeyFrameVerdict ApplyEntropyCriterion(const EntropyKeyFrameOptions& options, KeyFrameVerdict orb,
                                      std::optional<double> alpha, bool may_insert, EntropyEffect* effect);

// The bookkeeping of H_{k+1}: which keyframe k is the last, and the entropy of the first frame after it.
class EntropyReference {
 public:
  // Frame `frame_index` became keyframe k (of the current map): H_{k+1} is to be taken again.
  void KeyFrameMade(std::int64_t frame_index) {
    keyframe_frame_ = frame_index;
    h_first_.reset();
  }
  // The map was given up: no keyframe k until the next one.
  void Clear() {
    keyframe_frame_ = -1;
    h_first_.reset();
  }

  // Entropy of tracked frame `frame_index` from `pose`, its last pose-only solve (nothing when its covariance is
  // invalid). The first frame after k with an entropy sets H_{k+1}; alpha needs H_{k+1} < 0 (see above).
  FrameEntropy Observe(std::int64_t frame_index, const kernels::ba::PoseOptimizerResult& pose);

  std::optional<double> h_first() const { return h_first_; }  // H_{k+1}, once taken

 private:
  std::int64_t keyframe_frame_ = -1;  // k; -1: no keyframe in this map yet
  std::optional<double> h_first_;     // H_{k+1}
};

}  // namespace attslam::tracking
