// `attslam model info|quantize|eval|compare`: SalNavNet model files (kernels/cnn/model_file.h, format note in
// quantized_models/README.md), their int8 calibration, and their quality on held-out fixation data.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "kernels/cnn/model_file.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/eval/saliency_eval.h"
#include "runtime/io/image.h"
#include "runtime/saliency/saliency_source.h"

namespace attslam::cli {
namespace {

namespace cnn = kernels::cnn;
namespace fs = std::filesystem;

struct LayerRow {
  std::string name, kind;
  int cin = 0, cout = 0, out_h = 0, out_w = 0;
  double macs = 0.0;
};

// The convs in graph order with their output size and multiply-accumulates (as cnn::NetworkMacs counts them).
std::vector<LayerRow> Layers(const cnn::NetworkConfig& config) {
  const auto specs = cnn::ConvSpecs(config);
  std::vector<LayerRow> rows;
  int h = config.height, w = config.width;
  for (const cnn::GraphOp& op : cnn::GraphOps()) {
    if (op.kind == cnn::GraphOp::kMaxPool) h /= 2, w /= 2;
    if (op.kind == cnn::GraphOp::kUpsample) h *= 2, w *= 2;
    if (op.kind != cnn::GraphOp::kConv) continue;
    const cnn::ConvSpec& s = specs[op.conv];
    LayerRow r;
    r.name = cnn::ConvTensorPrefix(op.conv);
    r.kind = std::string(s.k == 3 ? "conv3x3" : "conv1x1") + (op.conv == cnn::kEmaConv        ? "+ema+relu"
                                                              : op.conv == cnn::kNumConvs - 1 ? "+sigmoid"
                                                                                              : "+relu");
    r.cin = s.cin, r.cout = s.cout, r.out_h = h, r.out_w = w;
    r.macs = static_cast<double>(h) * w * s.cout * s.k * s.k * s.cin;
    rows.push_back(r);
  }
  return rows;
}

int RunInfoSub(const ArgList& args) {
  const std::string path = args.positionals()[1];
  Result<cnn::SafetensorsFile> file = cnn::ReadSafetensors(path);
  if (!file.ok()) {
    PrintError("model", file.status());
    return kExitFailure;
  }
  Result<cnn::ModelHeader> header = cnn::ReadModelHeader(*file, path);
  if (!header.ok()) {
    PrintError("model", header.status());
    return kExitFailure;
  }
  // Load fully so that `info` also validates every tensor.
  bool has_calibration = false;
  if (header->precision == "f32") {
    Result<cnn::ModelF32> m = cnn::ModelF32FromSafetensors(*file, path);
    if (!m.ok()) {
      PrintError("model", m.status());
      return kExitFailure;
    }
  } else {
    Result<cnn::ModelQ8> m = cnn::ModelQ8FromSafetensors(*file, path);
    if (!m.ok()) {
      PrintError("model", m.status());
      return kExitFailure;
    }
    has_calibration = m->ranges.has_value();
  }
  const cnn::NetworkConfig& c = header->config;
  const std::vector<LayerRow> layers = Layers(c);
  long long params = 0;
  for (const cnn::StTensor& t : file->tensors) {
    if (t.name.rfind("salgan.", 0) == 0 && (t.name.ends_with(".weight") || t.name.ends_with(".bias"))) {
      params += t.NumElements();
    }
  }
  const double macs = cnn::NetworkMacs(c);
  if (args.Has("json")) {
    nlohmann::json j;
    j["path"] = path;
    j["format"] = cnn::kModelFormat;
    j["version"] = header->version;
    j["precision"] = header->precision;
    j["config"] = {{"height", c.height},
                   {"width", c.width},
                   {"width_multiplier", c.width_multiplier},
                   {"max_displacement", c.max_displacement}};
    j["parameters"] = params;
    j["macs_per_frame"] = macs;
    j["tensors"] = file->tensors.size();
    if (header->precision == "int8") j["has_calibration"] = has_calibration;
    nlohmann::json rows = nlohmann::json::array();
    for (const LayerRow& r : layers) {
      rows.push_back({{"name", r.name},
                      {"kind", r.kind},
                      {"cin", r.cin},
                      {"cout", r.cout},
                      {"output", {r.out_h, r.out_w, r.cout}},
                      {"macs", r.macs}});
    }
    j["layers"] = rows;
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }
  std::printf("%s: %s version %s, precision %s\n", path.c_str(), cnn::kModelFormat, header->version.c_str(),
              header->precision.c_str());
  std::printf("input %dx%d (HxW), width multiplier %g, max displacement %d\n", c.height, c.width,
              static_cast<double>(c.width_multiplier), c.max_displacement);
  std::printf("%-11s %-18s %6s %6s %12s %10s\n", "layer", "kind", "cin", "cout", "output HxW", "MMAC");
  for (const LayerRow& r : layers) {
    std::printf("%-11s %-18s %6d %6d %5dx%-6d %10.2f\n", r.name.c_str(), r.kind.c_str(), r.cin, r.cout, r.out_h,
                r.out_w, r.macs * 1e-6);
  }
  std::printf(
      "parameters %lld, %.3f GMAC per frame, %zu tensors%s\n", params, macs * 1e-9, file->tensors.size(),
      header->precision == "int8" ? (has_calibration ? ", with calibration ranges" : ", no calibration ranges") : "");
  return kExitOk;
}

// The .png/.jpg/.jpeg files of `dir`, sorted by name (calibration runs them as one clip, in order).
Result<std::vector<fs::path>> ListImages(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::NotFound(dir.string() + ": not a directory of images");
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg")) files.push_back(e.path());
  }
  if (ec) return Status::IoError(dir.string() + ": " + ec.message());
  if (files.empty()) return Status::NotFound(dir.string() + ": no .png/.jpg images");
  std::sort(files.begin(), files.end());
  return files;
}

// A BGR u8 frame at the network size: the container is verified first (runtime/io/image.h), then decoded.
Result<cv::Mat> LoadBgr(const fs::path& path, int height, int width) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return Status::NotFound(path.string() + ": cannot open");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    return Status::IoError(path.string() + ": read failed");
  }
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  ATTSLAM_RETURN_IF_ERROR(ext == ".png" ? io::VerifyPng(bytes, path.string()) : io::VerifyJpeg(bytes, path.string()));
  cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (img.empty()) return Status::ParseError(path.string() + ": cannot decode the image");
  cv::Mat out;
  cv::resize(img, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out.isContinuous() ? out : out.clone();
}

int RunQuantizeSub(const ArgList& args) {
  const std::string path = args.positionals()[1];
  const std::optional<std::string> calib = args.Get("calib"), out = args.Get("out");
  if (!calib || !out) {
    PrintError("model", Status::InvalidArgument(std::string(!calib ? "--calib" : "--out") +
                                                ": required by `attslam model quantize`"));
    return kExitUsage;
  }
  Result<long long> max_frames = args.GetInt("max-frames", 200);
  if (!max_frames.ok() || *max_frames < 1) {
    PrintError("model", max_frames.ok() ? Status::InvalidArgument("--max-frames: expected >= 1") : max_frames.status());
    return kExitUsage;
  }
  Result<cnn::ModelF32> model = cnn::LoadModelF32(path);
  if (!model.ok()) {
    PrintError("model", model.status());
    return kExitFailure;
  }
  Result<std::vector<fs::path>> images = ListImages(*calib);
  if (!images.ok()) {
    PrintError("model", images.status());
    return kExitFailure;
  }
  if (images->size() > static_cast<std::size_t>(*max_frames)) images->resize(static_cast<std::size_t>(*max_frames));
  const cnn::NetworkConfig& c = model->config;
  cnn::NetworkF32 net(c, model->weights);
  cnn::ActivationRanges ranges;
  {
    ProgressBar bar("calibrating", static_cast<long long>(images->size()));
    for (std::size_t i = 0; i < images->size(); ++i) {
      Result<cv::Mat> bgr = LoadBgr((*images)[i], c.height, c.width);
      if (!bgr.ok()) {
        PrintError("model", bgr.status());
        return kExitFailure;
      }
      net.Forward(bgr->ptr<std::uint8_t>(), &ranges);
      bar.Update(static_cast<long long>(i + 1));
    }
    bar.Finish();
  }
  Result<cnn::QuantizedWeights> q = cnn::QuantizeNetwork(c, model->weights, ranges);
  if (!q.ok()) {
    PrintError("model", q.status().WithContext("quantising " + path + " on " + *calib));
    return kExitFailure;
  }
  if (Status st = cnn::SaveModelQ8(*out, c, *q, &ranges); !st.ok()) {
    PrintError("model", st);
    return kExitFailure;
  }
  if (args.Has("json")) {
    nlohmann::json j = {{"model", path},
                        {"out", *out},
                        {"calibration_frames", images->size()},
                        {"max_out", ranges.max_out},
                        {"max_ema_pre", ranges.max_ema_pre}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("calibrated on %zu frames of %s, wrote %s (int8)\n", images->size(), calib->c_str(), out->c_str());
  }
  return kExitOk;
}

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// `attslam model eval MODEL --data SALIENCY_DIR --split SPLIT_CSV`: the model beside the centre-bias and
// spectral-residual baselines on the held-out images.
int RunEvalSub(const ArgList& args) {
  const std::string path = args.positionals()[1];
  const std::optional<std::string> data = args.Get("data"), split = args.Get("split");
  if (!data || !split) {
    PrintError("model", Status::InvalidArgument(std::string(!data ? "--data" : "--split") +
                                                ": required by `attslam model eval`"));
    return kExitUsage;
  }
  Result<kernels::Isa> isa = kernels::ParseIsa(args.Get("isa").value_or("auto"));
  if (!isa.ok()) {
    PrintError("model", isa.status().WithContext("--isa"));
    return kExitUsage;
  }
  Result<std::vector<eval::SaliencySample>> samples =
      eval::ReadSaliencySplit(*split, *data, args.Get("which").value_or("val"));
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
  if (!args.Has("no-baselines")) sources.push_back(&centre), sources.push_back(&spectral);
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
  if (args.Has("json")) {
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

// `attslam model compare MODEL_A MODEL_B --frames DIR`: CC between the two models' frame-size maps, frame by
// frame, the frames of DIR run as one clip (EMA and lambda active) through each model.
int RunCompareSub(const ArgList& args) {
  if (args.positionals().size() != 3) {
    PrintError("model", Status::InvalidArgument("compare: expected two model files"));
    return kExitUsage;
  }
  const std::optional<std::string> frames_dir = args.Get("frames");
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
    Result<std::unique_ptr<saliency::SalNavNetSaliency>> r =
        saliency::SalNavNetSaliency::Load(args.positionals()[1 + i]);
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
  if (args.Has("json")) {
    std::printf("%s\n", nlohmann::json{{"a", args.positionals()[1]},
                                       {"b", args.positionals()[2]},
                                       {"frames", images->size()},
                                       {"cc_mean", mean},
                                       {"cc_min", lo}}
                            .dump(2)
                            .c_str());
  } else {
    std::printf("%s vs %s on %zu frames of %s: CC mean %.4f, min %.4f\n", m[0]->name().c_str(), m[1]->name().c_str(),
                images->size(), frames_dir->c_str(), mean, lo);
  }
  return kExitOk;
}

}  // namespace

CommandSpec ModelCommandSpec() {
  CommandSpec s;
  s.name = "model";
  s.summary = "inspect a SalNavNet model file, or quantise an f32 model to int8";
  s.usage =
      "attslam model info MODEL [--json]\n"
      "       attslam model quantize MODEL --calib IMAGE_DIR --out MODEL_INT8 [--max-frames N] [--json]\n"
      "       attslam model eval MODEL --data SALIENCY_DIR --split SPLIT_CSV [--isa I] [--no-baselines] [--json]\n"
      "       attslam model compare MODEL_A MODEL_B --frames IMAGE_DIR [--json]";
  s.description =
      "SalNavNet models are safetensors files (quantized_models/README.md).\n"
      "info: validates MODEL and prints its precision, version, config, the conv layers with their shapes and the\n"
      "multiply-accumulates per frame at the configured input size.\n"
      "quantize: loads an f32 MODEL, runs it over the .png/.jpg frames of IMAGE_DIR in name order (one clip,\n"
      "resized to the network input) to collect activation ranges, quantises it (per-channel int8 weights, int32\n"
      "biases, fixed-point requantisation) and writes MODEL_INT8 with the ranges.\n"
      "eval: scores MODEL (f32 or int8) on the held-out rows of SPLIT_CSV (written by\n"
      "quantized_models/tools/train_lite.py) with CC, NSS, KL, SIM and AUC-Judd, beside the centre-bias and\n"
      "spectral-residual baselines.\n"
      "compare: runs the frames of IMAGE_DIR as one clip through both models and prints the CC of their maps.";
  s.options = {
      {"calib", "IMAGE_DIR", "quantize: calibration frames", ""},
      {"out", "FILE", "quantize: the int8 model to write", ""},
      {"max-frames", "N", "quantize: at most N calibration frames", "200"},
      {"data", "DIR", "eval: the saliency data folder (scene500/, mit1003_60/)", ""},
      {"split", "CSV", "eval: the split file", ""},
      {"which", "SPLIT", "eval: which rows to score: val, tune or train", "val"},
      {"isa", "ISA", "eval: int8 kernels, auto|scalar|avx2|neon", "auto"},
      {"no-baselines", "", "eval: score the model only", ""},
      {"frames", "DIR", "compare: frames run as one clip", ""},
      {"json", "", "print JSON", ""},
  };
  s.min_positionals = 2;
  s.max_positionals = 3;
  return s;
}

int RunModel(const ArgList& args) {
  const std::string& sub = args.positionals()[0];
  if (sub == "compare") return RunCompareSub(args);
  if (args.positionals().size() != 2) {
    PrintError("model", Status::InvalidArgument(sub + ": expected one model file"));
    return kExitUsage;
  }
  if (sub == "info") return RunInfoSub(args);
  if (sub == "quantize") return RunQuantizeSub(args);
  if (sub == "eval") return RunEvalSub(args);
  PrintError("model",
             Status::InvalidArgument("unknown subcommand '" + sub + "': expected info, quantize, eval or compare"));
  return kExitUsage;
}

}  // namespace attslam::cli
