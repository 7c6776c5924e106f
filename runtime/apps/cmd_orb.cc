// `attslam orb IMAGE_DIR`: time ORB extraction on a folder of frames, per stage, optionally next to cv::ORB.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "kernels/common/isa.h"
#include "kernels/orb/orb_extractor.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/frontend/orb_profile.h"

namespace attslam::cli {
namespace {

nlohmann::json StatsJson(const frontend::TimingStats& t) {
  return {{"mean_ms", t.mean_ms}, {"median_ms", t.median_ms}, {"min_ms", t.min_ms}, {"max_ms", t.max_ms}};
}

nlohmann::json ProfileJson(const frontend::OrbProfile& p, bool stages) {
  nlohmann::json j = {{"name", p.name},
                      {"frames_timed", p.frames},
                      {"total", StatsJson(p.total)},
                      {"keypoints", {{"mean", p.keypoints_mean}, {"min", p.keypoints_min}, {"max", p.keypoints_max}}},
                      {"keypoints_per_level", p.keypoints_per_level}};
  if (stages) {
    j["stages"] = {
        {"pyramid", StatsJson(p.pyramid)}, {"fast", StatsJson(p.fast)}, {"distribute", StatsJson(p.distribute)},
        {"orient", StatsJson(p.orient)},   {"blur", StatsJson(p.blur)}, {"describe", StatsJson(p.describe)}};
  }
  return j;
}

void PrintProfile(const frontend::OrbProfile& p, bool stages) {
  std::printf("%-14s mean %7.3f ms  median %7.3f ms  (min %.3f, max %.3f; %d frames timed)\n", p.name.c_str(),
              p.total.mean_ms, p.total.median_ms, p.total.min_ms, p.total.max_ms, p.frames);
  if (stages) {
    const std::pair<const char*, const frontend::TimingStats*> rows[] = {
        {"pyramid", &p.pyramid}, {"fast", &p.fast}, {"distribute", &p.distribute},
        {"orient", &p.orient},   {"blur", &p.blur}, {"describe", &p.describe}};
    for (const auto& [name, t] : rows) {
      std::printf("  %-12s mean %7.3f ms  median %7.3f ms\n", name, t->mean_ms, t->median_ms);
    }
  }
  std::printf("  keypoints    mean %.1f  min %d  max %d  per level:", p.keypoints_mean, p.keypoints_min,
              p.keypoints_max);
  for (double c : p.keypoints_per_level) std::printf(" %.1f", c);
  std::printf("\n");
}

}  // namespace

CommandText OrbCommandText() {
  CommandText t;
  t.name = "orb";
  t.summary = "time ORB extraction on a folder of frames, per stage, optionally next to cv::ORB";
  t.usage =
      "attslam orb IMAGE_DIR [--features N] [--levels L] [--scale S] [--isa auto|scalar|avx2|neon] [--repeat R] "
      "[--two-threads] [--compare-opencv] [--json]";
  t.description =
      "Extracts ORB features (ORB-SLAM's algorithm on the SIMD kernels of kernels/orb) from every .png/.jpg of\n"
      "IMAGE_DIR, R times after one untimed pass, and prints the mean and median milliseconds per frame with the\n"
      "time of each stage and the keypoint counts. --compare-opencv times cv::ORB::detectAndCompute with the same\n"
      "features, levels, scale and FAST threshold in the same run, frame by frame alternately, both on one\n"
      "thread; the ratio is also given per pass. The ISA is --isa, else ATTSLAM_ISA, else the best this CPU runs.";
  return t;
}

int RunOrb(const std::vector<std::string>& argv) {
  const CommandText text = OrbCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  std::string image_dir;
  long long features = 1000, levels = 8, repeat = 3;
  double scale = 1.2;
  std::optional<std::string> isa_name;
  bool two_threads = false, compare = false, json = false;
  app.add_option("IMAGE_DIR", image_dir, "folder of .png/.jpg frames")->type_name("")->required();
  app.add_option("--features", features, "features per frame")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_option("--levels", levels, "pyramid levels")->type_name("L")->check(ExpectInteger())->capture_default_str();
  app.add_option("--scale", scale, "scale factor between levels")
      ->type_name("S")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--isa", isa_name, "auto, scalar, avx2 or neon")->type_name("NAME");
  app.add_option("--repeat", repeat, "timed passes over the frames")
      ->type_name("R")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_flag("--two-threads", two_threads, "split the pyramid levels over two threads");
  app.add_flag("--compare-opencv", compare, "also time cv::ORB with equal settings");
  app.add_flag("--json", json, "print JSON");
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;
  if (repeat < 1 || repeat > 1000) {
    PrintError("orb", Status::InvalidArgument("--repeat: expected 1..1000, found " + std::to_string(repeat)));
    return kExitUsage;
  }
  kernels::orb::OrbExtractorOptions options;
  options.features = static_cast<int>(std::clamp<long long>(features, -1, 10000000));
  options.levels = static_cast<int>(std::clamp<long long>(levels, -1, 1000));
  options.scale_factor = static_cast<float>(scale);
  options.two_threads = two_threads;
  if (Status st = options.Validate(); !st.ok()) {
    PrintError("orb", st);
    return kExitUsage;
  }
  Result<kernels::Isa> isa = isa_name ? kernels::ParseIsa(*isa_name) : kernels::IsaFromEnvironment();
  if (!isa.ok()) {
    PrintError("orb", isa.status());
    return kExitUsage;
  }
  Result<std::vector<cv::Mat>> frames = frontend::LoadImageFolder(image_dir);
  if (!frames.ok()) {
    PrintError("orb", frames.status());
    return kExitFailure;
  }
  auto extractor = kernels::orb::OrbExtractor::Create(options, *isa);
  if (!extractor.ok()) {
    PrintError("orb", extractor.status());
    return kExitFailure;
  }
  std::optional<frontend::OrbProfile> ours, theirs;
  std::optional<frontend::OrbComparison> comparison;
  if (compare) {
    cv::setNumThreads(1);  // one core for cv::ORB too (its parallel_for would otherwise use every core)
    Result<frontend::OrbComparison> c =
        frontend::ProfileOrbAgainstOpenCv(**extractor, *frames, static_cast<int>(repeat));
    if (!c.ok()) {
      PrintError("orb", c.status());
      return kExitFailure;
    }
    comparison = *c;
    ours = comparison->ours;
    theirs = comparison->theirs;
  } else {
    Result<frontend::OrbProfile> p = frontend::ProfileOrb(**extractor, *frames, static_cast<int>(repeat));
    if (!p.ok()) {
      PrintError("orb", p.status());
      return kExitFailure;
    }
    ours = *p;
  }
  const cv::Size size = frames->front().size();
  if (json) {
    nlohmann::json j = {{"image_dir", image_dir},
                        {"frames", frames->size()},
                        {"width", size.width},
                        {"height", size.height},
                        {"features", options.features},
                        {"levels", options.levels},
                        {"scale", options.scale_factor},
                        {"two_threads", options.two_threads},
                        {"repeat", repeat},
                        {"isa", kernels::IsaName(*isa)},
                        {"cpu_features", kernels::DescribeCpuFeatures()},
                        {"attslam", ProfileJson(*ours, true)}};
    if (comparison) {
      j["opencv"] = ProfileJson(*theirs, false);
      j["median_ratio_vs_opencv"] = ours->total.median_ms / theirs->total.median_ms;
      j["pass_ratios_vs_opencv"] = comparison->pass_ratios;
      j["median_pass_ratio_vs_opencv"] = comparison->median_pass_ratio;
    }
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }
  std::printf("%zu frames of %dx%d from %s; %d features, %d levels, scale %.3g, %s, %s\n", frames->size(), size.width,
              size.height, image_dir.c_str(), options.features, options.levels,
              static_cast<double>(options.scale_factor), options.two_threads ? "two threads" : "one thread",
              kernels::DescribeCpuFeatures().c_str());
  PrintProfile(*ours, true);
  if (comparison) {
    PrintProfile(*theirs, false);
    std::printf("median ratio attslam / cv::ORB: %.3f over all frames; per pass:",
                ours->total.median_ms / theirs->total.median_ms);
    for (double r : comparison->pass_ratios) std::printf(" %.3f", r);
    std::printf(" (median %.3f)\n", comparison->median_pass_ratio);
  }
  return kExitOk;
}

}  // namespace attslam::cli
