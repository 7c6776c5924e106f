// `attslam model`, shared by its two source files: cmd_model.cc (options, info, quantize) and cmd_model_score.cc
// (eval, compare).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "kernels/common/status.h"

namespace attslam::cli::model {

// The command line as given: the subcommand and its model files, and the options of all four subcommands.
struct ModelArgs {
  std::string subcommand;           // info, quantize, eval or compare
  std::vector<std::string> models;  // compare: two, else one
  std::optional<std::string> calib, out;
  long long max_frames = 200;
  std::optional<std::string> data, split;
  std::string which = "val";
  std::string isa = "auto";
  bool no_baselines = false;
  std::optional<std::string> frames;
  bool json = false;
};

// The .png/.jpg/.jpeg files of `dir`, sorted by name (calibration runs them as one clip, in order).
Result<std::vector<std::filesystem::path>> ListImages(const std::filesystem::path& dir);

// `attslam model eval MODEL --data SALIENCY_DIR --split SPLIT_CSV`: the model beside the centre-bias and
// spectral-residual baselines on the held-out images.
int RunEvalSub(const ModelArgs& args);
// `attslam model compare MODEL_A MODEL_B --frames DIR`: CC between the two models' frame-size maps, frame by
// frame, the frames of DIR run as one clip (EMA and lambda active) through each model.
int RunCompareSub(const ModelArgs& args);

}  // namespace attslam::cli::model
