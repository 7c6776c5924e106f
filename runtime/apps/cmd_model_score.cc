// `attslam model eval` and `attslam model compare`: a SalNavNet model's quality on held-out fixation data, and two
// models side by side on a clip.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "kernels/common/isa.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/cmd_model.h"
#include "runtime/eval/saliency_eval.h"
#include "runtime/saliency/saliency_source.h"

namespace attslam::cli::model {
namespace {

namespace fs = std::filesystem;

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

int RunEvalSub(const ModelArgs& args) {
  const std::string path = args.models[0];
  const std::optional<std::string>& data = args.data;
  const std::optional<std::string>& split = args.split;
  if (!data || !split) {
    PrintError("model", Status::InvalidArgument(std::string(!data ? "--data" : "--split") +
                                                ": required by `attslam model eval`"));
    return kExitUsage;
  }
  Result<kernels::Isa> isa = kernels::ParseIsa(args.isa);
  if (!isa.ok()) {
    PrintError("model", isa.status().WithContext("--isa"));
    return kExitUsage;
  }
  Result<std::vector<eval::SaliencySample>> samples = eval::ReadSaliencySplit(*split, *data, args.which);
  if (!samples.ok()) {
    PrintError("model", samples.status());
    return kExitFailure;
  }
  Result<std::unique_ptr<saliency::SalNavNetSaliency>> model = saliency::SalNavNetSaliency::Load(path, *isa);
  if (!model.ok()) {
    PrintError("model", model.status());
    return kExitFailure;
  }
  saliency::CenterBiasSaliency centre;
  saliency::SpectralResidualSaliency spectral;
  std::vector<saliency::SaliencySource*> sources = {model->get()};
  if (!args.no_baselines) sources.push_back(&centre), sources.push_back(&spectral);
  std::vector<eval::SaliencyEvalRow> rows;
  for (saliency::SaliencySource* src : sources) {
    std::fprintf(stderr, "scoring %s on %zu images\n", src->name().c_str(), samples->size());
    Result<std::vector<eval::SaliencyEvalRow>> r = eval::EvaluateSaliency(*src, *samples);
    if (!r.ok()) {
      PrintError("model", r.status().WithContext("evaluating " + src->name()));
      return kExitFailure;
    }
    rows.insert(rows.end(), r->begin(), r->end());
  }
  if (args.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const eval::SaliencyEvalRow& r : rows) {
      nlohmann::json o = {{"source", r.source},
                          {"dataset", r.dataset},
                          {"images", r.images},
                          {"cc", r.mean.cc},
                          {"kl", r.mean.kl},
                          {"sim", r.mean.sim},
                          {"ms_per_image", r.ms_per_image},
                          {"images_with_fixations", r.images_with_fixations}};
      if (r.images_with_fixations > 0) o["nss"] = r.mean.nss, o["auc_judd"] = r.mean.auc_judd;
      j.push_back(o);
    }
    std::printf("%s\n", nlohmann::json{{"model", path}, {"split", *split}, {"rows", j}}.dump(2).c_str());
    return kExitOk;
  }
  std::printf("held-out images of %s (%s)\n\n", split->c_str(), data->c_str());
  std::printf("| source | dataset | images | CC | NSS | KL | SIM | AUC-Judd | ms/image |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const eval::SaliencyEvalRow& r : rows) {
    const bool fix = r.images_with_fixations > 0;
    std::printf("| %s | %s | %d | %s | %s | %s | %s | %s | %s |\n", r.source.c_str(), r.dataset.c_str(), r.images,
                Fixed(r.mean.cc, 3).c_str(), fix ? Fixed(r.mean.nss, 3).c_str() : "n/a", Fixed(r.mean.kl, 3).c_str(),
                Fixed(r.mean.sim, 3).c_str(), fix ? Fixed(r.mean.auc_judd, 3).c_str() : "n/a",
                Fixed(r.ms_per_image, 1).c_str());
  }
  std::printf(
      "\nNSS and AUC-Judd are means over the images with fixation points (%d of %d in \"all\"); CC, KL, SIM\n"
      "over every image. Each image is scored at its own resolution.\n",
      rows.back().images_with_fixations, rows.back().images);
  return kExitOk;
}

int RunCompareSub(const ModelArgs& args) {
  if (args.models.size() != 2) {
    PrintError("model", Status::InvalidArgument("compare: expected two model files"));
    return kExitUsage;
  }
  const std::optional<std::string>& frames_dir = args.frames;
  if (!frames_dir) {
    PrintError("model", Status::InvalidArgument("--frames: required by `attslam model compare`"));
    return kExitUsage;
  }
  Result<std::vector<fs::path>> images = ListImages(*frames_dir);
  if (!images.ok()) {
    PrintError("model", images.status());
    return kExitFailure;
  }
  std::unique_ptr<saliency::SalNavNetSaliency> m[2];
  for (int i = 0; i < 2; ++i) {
    Result<std::unique_ptr<saliency::SalNavNetSaliency>> r = saliency::SalNavNetSaliency::Load(args.models[i]);
    if (!r.ok()) {
      PrintError("model", r.status());
      return kExitFailure;
    }
    m[i] = std::move(*r);
  }
  double sum = 0, lo = 1;
  cv::Mat map[2];
  for (const fs::path& p : *images) {
    cv::Mat img = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
    if (img.empty() || img.depth() != CV_8U || (img.channels() != 1 && img.channels() != 3)) {
      PrintError("model", Status::ParseError(p.string() + ": cannot read an 8-bit gray or BGR image"));
      return kExitFailure;
    }
    for (int i = 0; i < 2; ++i) {
      if (Status st = m[i]->Predict(img, map[i]); !st.ok()) {
        PrintError("model", st.WithContext(p.string()));
        return kExitFailure;
      }
    }
    Result<double> cc = eval::CorrelationCoefficient(map[0], map[1]);
    if (!cc.ok()) {
      PrintError("model", cc.status().WithContext(p.string()));
      return kExitFailure;
    }
    sum += *cc, lo = std::min(lo, *cc);
  }
  const double mean = sum / static_cast<double>(images->size());
  if (args.json) {
    std::printf(
        "%s\n",
        nlohmann::json{
            {"a", args.models[0]}, {"b", args.models[1]}, {"frames", images->size()}, {"cc_mean", mean}, {"cc_min", lo}}
            .dump(2)
            .c_str());
  } else {
    std::printf("%s vs %s on %zu frames of %s: CC mean %.4f, min %.4f\n", m[0]->name().c_str(), m[1]->name().c_str(),
                images->size(), frames_dir->c_str(), mean, lo);
  }
  return kExitOk;
}

}  // namespace attslam::cli::model
