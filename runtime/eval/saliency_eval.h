// Scoring saliency sources on a held-out split of fixation datasets (scene500, mit1003_60 of ../shared/data/saliency).
//
// The split is the CSV that quantized_models/tools/train_lite.py writes next to the model it trains:
//   dataset,image,map,fixations,split        paths relative to <data_root>/<dataset>/; fixations may be empty;
//                                            split is train, tune (held out of training, picks the epoch) or val
// Each image is scored at its own resolution against its density map (CC, KL, SIM) and, where the dataset has
// fixation points, its fixation map (NSS, AUC-Judd), with the metrics of saliency_metrics.h. Every image is its own
// clip: SalNavNet is Reset before each.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/eval/saliency_metrics.h"
#include "runtime/saliency/saliency_source.h"

namespace attslam::eval {

struct SaliencySample {
  std::string dataset;
  std::filesystem::path image, density, fixations;  // fixations empty when the dataset has none
};

// The rows of `split_csv` whose split column equals `which`, with absolute paths under data_root. Errors name the
// file and line: a missing column, an unknown split value, a referenced file that does not exist, no rows at all.
Result<std::vector<SaliencySample>> ReadSaliencySplit(const std::filesystem::path& split_csv,
                                                      const std::filesystem::path& data_root,
                                                      const std::string& which = "val");

struct SaliencyEvalRow {
  std::string source, dataset;
  int images = 0;
  int images_with_fixations = 0;  // NSS and AUC-Judd are means over these; 0: not available
  SaliencyScores mean;            // per-image means
  double ms_per_image = 0;        // Predict only (decoding and scoring excluded)
};

// One row per dataset (in order of first appearance), then an "all" row when there are several datasets.
Result<std::vector<SaliencyEvalRow>> EvaluateSaliency(saliency::SaliencySource& source,
                                                      const std::vector<SaliencySample>& samples);

}  // namespace attslam::eval
