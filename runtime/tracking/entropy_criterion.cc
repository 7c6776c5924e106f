#include "runtime/tracking/entropy_criterion.h"

#include "runtime/eval/entropy.h"

namespace attslam::tracking {

KeyFrameVerdict ApplyEntropyCriterion(const EntropyKeyFrameOptions& options, KeyFrameVerdict orb,
                                      std::optional<double> alpha, bool may_insert, EntropyEffect* effect) {
  *effect = EntropyEffect::kNone;
  if (!alpha) return orb;
  const double t = options.threshold;
  if (options.vetoes() && *alpha > t && orb != KeyFrameVerdict::kNo) {
    if (orb == KeyFrameVerdict::kInsert) *effect = EntropyEffect::kVetoed;
    return KeyFrameVerdict::kNo;
  }
  if (options.triggers() && *alpha < t && orb == KeyFrameVerdict::kNo && may_insert) {
    *effect = EntropyEffect::kTriggered;
    return KeyFrameVerdict::kInsert;
  }
  return orb;
}

FrameEntropy EntropyReference::Observe(std::int64_t frame_index, const kernels::ba::PoseOptimizerResult& pose) {
  FrameEntropy e;
  if (!pose.covariance_valid) return e;
  e.log_det_covariance = pose.log_det_covariance;
  e.h = eval::GaussianEntropy(pose.log_det_covariance);
  if (keyframe_frame_ >= 0 && frame_index > keyframe_frame_ && !h_first_) h_first_ = e.h;
  if (h_first_ && *h_first_ < 0.0) e.alpha = eval::EntropyRatio(*e.h, *h_first_);
  return e;
}

}  // namespace attslam::tracking
