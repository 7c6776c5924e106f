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
#include "runtime/apps/cmd_model.h"
#include "runtime/apps/commands.h"
#include "runtime/io/image.h"

namespace attslam::cli {
namespace model {

namespace fs = std::filesystem;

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

namespace {

namespace cnn = kernels::cnn;

void AddOptions(CLI::App& app, ModelArgs& a) {
  app.add_option("SUBCOMMAND", a.subcommand, "info, quantize, eval or compare")->type_name("")->required();
  app.add_option("MODEL", a.models, "the model file; compare: MODEL_A MODEL_B")
      ->type_name("")
      ->expected(1, 2)
      ->required();
  app.add_option("--calib", a.calib, "quantize: calibration frames")->type_name("IMAGE_DIR");
  app.add_option("--out", a.out, "quantize: the int8 model to write")->type_name("FILE");
  app.add_option("--max-frames", a.max_frames, "quantize: at most N calibration frames")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_option("--data", a.data, "eval: the saliency data folder (scene500/, mit1003_60/)")->type_name("DIR");
  app.add_option("--split", a.split, "eval: the split file")->type_name("CSV");
  app.add_option("--which", a.which, "eval: which rows to score: val, tune or train")
      ->type_name("SPLIT")
      ->capture_default_str();
  app.add_option("--isa", a.isa, "eval: int8 kernels, auto|scalar|avx2|neon")->type_name("ISA")->capture_default_str();
  app.add_flag("--no-baselines", a.no_baselines, "eval: score the model only");
  app.add_option("--frames", a.frames, "compare: frames run as one clip")->type_name("DIR");
  app.add_flag("--json", a.json, "print JSON");
}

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

int RunInfoSub(const ModelArgs& args) {
  const std::string path = args.models[0];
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
  if (args.json) {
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

int RunQuantizeSub(const ModelArgs& args) {
  const std::string path = args.models[0];
  const std::optional<std::string>& calib = args.calib;
  const std::optional<std::string>& out = args.out;
  if (!calib || !out) {
    PrintError("model", Status::InvalidArgument(std::string(!calib ? "--calib" : "--out") +
                                                ": required by `attslam model quantize`"));
    return kExitUsage;
  }
  const long long max_frames = args.max_frames;
  if (max_frames < 1) {
    PrintError("model", Status::InvalidArgument("--max-frames: expected >= 1"));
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
  if (images->size() > static_cast<std::size_t>(max_frames)) images->resize(static_cast<std::size_t>(max_frames));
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
  if (args.json) {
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

}  // namespace
}  // namespace model

CommandText ModelCommandText() {
  CommandText t;
  t.name = "model";
  t.summary = "inspect a SalNavNet model file, or quantise an f32 model to int8";
  t.usage =
      "attslam model info MODEL [--json]\n"
      "       attslam model quantize MODEL --calib IMAGE_DIR --out MODEL_INT8 [--max-frames N] [--json]\n"
      "       attslam model eval MODEL --data SALIENCY_DIR --split SPLIT_CSV [--isa I] [--no-baselines] [--json]\n"
      "       attslam model compare MODEL_A MODEL_B --frames IMAGE_DIR [--json]";
  t.description =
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
  return t;
}

int RunModel(const std::vector<std::string>& argv) {
  const CommandText text = ModelCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  model::ModelArgs args;
  model::AddOptions(app, args);
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;
  const std::string& sub = args.subcommand;
  if (sub == "compare") return model::RunCompareSub(args);
  if (args.models.size() != 1) {
    PrintError("model", Status::InvalidArgument(sub + ": expected one model file"));
    return kExitUsage;
  }
  if (sub == "info") return model::RunInfoSub(args);
  if (sub == "quantize") return model::RunQuantizeSub(args);
  if (sub == "eval") return model::RunEvalSub(args);
  PrintError("model",
             Status::InvalidArgument("unknown subcommand '" + sub + "': expected info, quantize, eval or compare"));
  return kExitUsage;
}

}  // namespace attslam::cli
