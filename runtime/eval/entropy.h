// Entropy of motion estimates (Attention-SLAM, Li et al. 2020, section III-C), from the covariance that pose-only
// optimisation returns (kernels/ba/pose_optimizer.h: Sigma = H^-1 in the se(3) tangent space).
//
//   H(xi)  = 0.5 m (1 + ln 2 pi) + 0.5 ln |Sigma|,  m = 6       the differential entropy of a Gaussian pose
//   alpha  = H(xi_k:k+j) / H(xi_k:k+1)                          the entropy ratio: the motion from keyframe k to
//                                                               the current frame j against that to k's next frame
// A frame whose alpha is above the threshold (0.9 in the paper) is not made a keyframe (tracking/keyframe_decision).
#pragma once

namespace attslam::eval {

inline constexpr int kPoseDof = 6;

// 0.5 m (1 + ln 2 pi) + 0.5 log_det_covariance, in nats.
double GaussianEntropy(double log_det_covariance, int dof = kPoseDof);

// H_current / H_first. Entropies of well-constrained poses are negative (|Sigma| << 1), so the ratio of two
// negative numbers: alpha < 1 when the current motion is less certain (H closer to 0) than the first step's.
// NaN when h_first is 0 (no reference).
double EntropyRatio(double h_current, double h_first);

}  // namespace attslam::eval
