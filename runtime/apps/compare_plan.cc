#include "runtime/apps/compare_plan.h"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <set>
#include <string_view>

#include "runtime/core/options.h"
#include "runtime/io/sequence.h"
#include "runtime/io/text_file.h"
#include "runtime/saliency/keypoint_weights.h"
#include "runtime/saliency/source_spec.h"

namespace attslam::cli {

namespace fs = std::filesystem;

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  if (text.empty()) return items;
  for (std::string_view item : io::SplitOn(text, ',')) items.emplace_back(item);  // trimmed, empties kept
  return items;
}

std::string FolderName(const std::string& text) {
  std::string out;
  for (char ch : text) {
    const bool keep = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '.' ||
                      ch == '_' || ch == '-';
    out += keep ? ch : '_';
  }
  return out;
}

std::vector<std::string> SequenceLabels(const std::vector<fs::path>& dirs) {
  std::vector<std::string> labels;
  std::set<std::string> taken;
  for (const fs::path& dir : dirs) {
    fs::path p = dir.lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // "seq/" -> "seq"
    std::string name = FolderName(p.filename().string());
    if (name.empty() || name == "." || name == "..") name = "sequence";
    std::string label = name;
    for (int n = 2; taken.count(label) > 0; ++n) label = name + "-" + std::to_string(n);  // also past a real "seq-2"
    taken.insert(label);
    labels.push_back(label);
  }
  return labels;
}

Result<ComparePlan> MakeComparePlan(const CompareOptions& o) {
  if (o.runs < 1) return Status::InvalidArgument("--runs: expected at least 1, got " + std::to_string(o.runs));
  if (o.threads != 1 && o.threads != 2) {
    return Status::InvalidArgument("--threads: expected 1 or 2, got " + std::to_string(o.threads));
  }
  if (o.max_frames == 0 || o.max_frames < -1) {
    return Status::InvalidArgument("--max-frames: expected at least 1, got " + std::to_string(o.max_frames));
  }
  if (o.floor) {
    saliency::WeightOptions w;
    w.floor = *o.floor;
    if (Status st = w.Validate(); !st.ok()) return Status::InvalidArgument("--saliency-floor: " + st.message());
  }
  std::vector<saliency::SaliencySpec> specs;
  std::set<std::string> names;
  for (const std::string& item : SplitList(o.sources)) {
    if (item.empty()) return Status::InvalidArgument("--sources: an empty item in '" + o.sources + "'");
    Result<saliency::SaliencySpec> spec = saliency::SaliencySpec::Parse(item);
    if (!spec.ok()) return spec.status().WithContext("--sources");
    if (!names.insert(spec->ToString()).second) {
      return Status::InvalidArgument("--sources: '" + item + "' is listed twice");
    }
    specs.push_back(*spec);
  }
  std::vector<std::string> modes;
  for (const std::string& item : SplitList(o.entropy)) {
    if (item.empty()) return Status::InvalidArgument("--entropy: an empty item in '" + o.entropy + "'");
    if (!ParseEntropyMode(item)) {  // the names `attslam run --entropy` takes (core/options.h)
      return Status::InvalidArgument("--entropy: expected a list of off, veto, trigger, both; got '" + item + "'");
    }
    if (std::find(modes.begin(), modes.end(), item) != modes.end()) {
      return Status::InvalidArgument("--entropy: '" + item + "' is listed twice");
    }
    modes.push_back(item);
  }

  // The command line is well formed; now what it names must exist.
  for (const saliency::SaliencySpec& spec : specs) {
    const bool int8 = spec.kind == saliency::SaliencyKind::kSalNavNet;
    if (int8 || spec.kind == saliency::SaliencyKind::kSalNavNetF32) {
      const fs::path model = o.model_dir / (int8 ? saliency::kLiteInt8ModelFile : saliency::kLiteF32ModelFile);
      if (!fs::is_regular_file(model)) {
        return Status::NotFound("--sources " + spec.ToString() + ": no model file " + model.string() +
                                " (set --model-dir)");
      }
    }
    if (spec.kind == saliency::SaliencyKind::kMaps && !fs::is_directory(spec.maps_dir)) {
      return Status::NotFound("--sources " + spec.ToString() + ": no folder " + spec.maps_dir.string());
    }
  }
  io::OpenSequenceOptions open;
  if (!o.settings.empty()) open.settings = o.settings;
  for (const fs::path& dir : o.sequences) {
    if (!fs::is_directory(dir)) return Status::NotFound("sequence folder " + dir.string() + " does not exist");
    if (Result<io::Sequence> s = io::OpenSequence(dir, open); !s.ok()) return s.status();
  }

  ComparePlan plan;
  plan.sequence_dirs = o.sequences;
  plan.table.sequences = SequenceLabels(o.sequences);
  for (const saliency::SaliencySpec& spec : specs) {
    for (const std::string& mode : modes) {
      plan.table.configs.push_back({spec.ToString(), mode});
      plan.config_dirs.push_back(FolderName(spec.ToString()) + "_" + mode);
    }
  }
  return plan;
}

std::vector<std::string> RunArguments(const CompareOptions& o, const fs::path& sequence, const fs::path& out,
                                      const eval::CompareConfig& config) {
  std::vector<std::string> a = {"run",       sequence.string(),         "--out",      out.string(),
                                "--threads", std::to_string(o.threads), "--saliency", config.source};
  if (config.entropy != "off") a.insert(a.end(), {"--entropy", config.entropy});
  if (o.floor) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.17g", *o.floor);
    a.insert(a.end(), {"--saliency-floor", buf});
  }
  if (o.pass_model_dir) a.insert(a.end(), {"--model-dir", o.model_dir.string()});
  if (!o.settings.empty()) a.insert(a.end(), {"--config", o.settings.string()});
  if (o.max_frames > 0) a.insert(a.end(), {"--max-frames", std::to_string(o.max_frames)});
  return a;
}

}  // namespace attslam::cli
