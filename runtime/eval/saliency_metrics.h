// Saliency evaluation metrics of the MIT saliency benchmark (Bylinskii, Judd, Oliva, Torralba, Durand, "What do
// different evaluation metrics tell us about saliency models?", TPAMI 2019), following the benchmark's MATLAB code
// (cvzoya/saliency, code_forMetrics/*.m) so numbers compare one to one.
//
// Inputs: single-channel CV_8U, CV_32F or CV_64F maps of one size (no resizing: a size mismatch is an error), all
// values finite. Everything is computed in double. S = saliency (the prediction), G = density (the continuous
// ground-truth fixation map), F = fixations (binary: a pixel is fixated iff its value is non-zero).
//
//   CC   = sum (S - mean S)(G - mean G) / sqrt(sum (S - mean S)^2 sum (G - mean G)^2)      (Pearson, corr2)
//   NSS  = mean over fixated pixels of (S - mean S) / std S, std the sample std (divide by n - 1, MATLAB's std;
//          numpy's ddof=0 gives NSS larger by sqrt(n / (n - 1)), negligible for images)
//   KL   = sum g log(eps + g / (s + eps)),  s = S / sum S, g = G / sum G, eps = 2.2204e-16 (MATLAB eps);
//          KL(density || saliency), 0 for identical maps, lower is better
//   SIM  = sum min(s, g),  s and g first rescaled to [0, 1] by (x - min) / (max - min), then to sum 1
//   AUC-Judd: sort pixels by saliency, descending. At the threshold of the i-th fixated pixel (i = 1..Nf)
//          TP = i / Nf and FP = (pixels above the threshold that are not fixated) / (Npix - Nf); the area under
//          (0,0), (FP_i, TP_i), (1,1) by the trapezoid rule.
//
// Ties in AUC-Judd: the MIT code adds rand / 1e7 to the map so that the ranking has no ties. Here equal saliency
// values are ordered by a fixed-seed hash of the pixel index instead: the same effect as an infinitesimal random
// jitter (tied pixels in a pseudo-random order, distinct values never reordered), deterministic from call to call.
//
// Degenerate inputs, where the benchmark returns NaN, are InvalidArgument here: a constant saliency map (CC, NSS,
// SIM, AUC-Judd: no ranking, zero variance) or constant density map (CC, SIM); an all-zero map or a negative
// value (KL, SIM: not a distribution); an empty fixation map (NSS, AUC-Judd) or one that fixates every pixel
// (AUC-Judd: no negatives). Constant maps are valid for KL (the uniform distribution).
#pragma once

#include <opencv2/core.hpp>

#include "kernels/common/status.h"

namespace attslam::eval {

Result<double> CorrelationCoefficient(const cv::Mat& saliency, const cv::Mat& density);
Result<double> NormalizedScanpathSaliency(const cv::Mat& saliency, const cv::Mat& fixations);
Result<double> KlDivergence(const cv::Mat& saliency, const cv::Mat& density);
Result<double> Similarity(const cv::Mat& saliency, const cv::Mat& density);
Result<double> AucJudd(const cv::Mat& saliency, const cv::Mat& fixations);

struct SaliencyScores {
  double cc = 0;        // [-1, 1], higher is better
  double nss = 0;       // z-score units, higher is better, 0 = chance
  double kl = 0;        // >= 0 (up to eps), lower is better
  double sim = 0;       // [0, 1], higher is better
  double auc_judd = 0;  // [0, 1], higher is better, 0.5 = chance
};
// All five; the first error of any metric (with the metric's name as context) otherwise.
Result<SaliencyScores> ScoreSaliency(const cv::Mat& saliency, const cv::Mat& density, const cv::Mat& fixations);

}  // namespace attslam::eval
