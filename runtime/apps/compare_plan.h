// What `attslam compare` will run, checked before the first run starts: the configurations (every --sources source
// with every --entropy mode), the sequences' labels and folders, and the command line of each run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/eval/compare_table.h"

namespace attslam::cli {

// The command line of `attslam compare`, as parsed.
struct CompareOptions {
  std::vector<std::filesystem::path> sequences;
  std::filesystem::path out;
  std::filesystem::path settings;   // --config; empty: none
  std::filesystem::path model_dir;  // where the SalNavNet files are checked for (and --model-dir of each run)
  bool pass_model_dir = false;      // --model-dir was given: hand it on to each run
  int runs = 3;
  int threads = 2;
  std::int64_t max_frames = -1;  // < 0: every frame
  std::string sources = "none,salnavnet";
  std::string entropy = "off";
  std::optional<double> floor;  // --saliency-floor, when given
};

struct ComparePlan {
  eval::CompareTable table;                          // sequences (labels) and configs, no runs yet
  std::vector<std::filesystem::path> sequence_dirs;  // parallel to table.sequences
  std::vector<std::string> config_dirs;              // parallel to table.configs: "<source>_<entropy>"
};

// The plan, or the first thing wrong: InvalidArgument naming the flag for a malformed value (an unknown source
// by saliency::SaliencySpec::Parse, an entropy mode not in off|veto|trigger|both, an empty or repeated list item,
// --runs < 1, --threads not 1 or 2, --max-frames 0, --saliency-floor outside 0..255); NotFound or ParseError for
// what the world lacks (a sequence folder that is missing or not a sequence, a SalNavNet model file, a maps:
// folder). Configurations are source-major: none/off, none/veto, salnavnet/off, ...
Result<ComparePlan> MakeComparePlan(const CompareOptions& options);

// "a, b,c" -> {"a", "b", "c"}; an empty item (",,", a trailing comma) is kept as "" for the caller to reject.
std::vector<std::string> SplitList(const std::string& text);

// A folder name for any text: characters other than [A-Za-z0-9._-] become '_' (maps:DIR has ':' and '/').
std::string FolderName(const std::string& text);

// The sequences' labels: their folder names ("seq/" -> "seq"), with "-2", "-3", ... for a name seen before.
std::vector<std::string> SequenceLabels(const std::vector<std::filesystem::path>& dirs);

// The arguments after the executable of `attslam run` for one run of `config` on `sequence`, writing to `out`.
// --entropy is passed only for a mode other than off: without it, run uses ORB-SLAM's keyframe rule.
std::vector<std::string> RunArguments(const CompareOptions& options, const std::filesystem::path& sequence,
                                      const std::filesystem::path& out, const eval::CompareConfig& config);

}  // namespace attslam::cli
