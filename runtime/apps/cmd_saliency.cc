// `attslam saliency`: the saliency map of every frame of a sequence, in the Salient-EuRoC layout that
// `attslam run --saliency maps:DIR` reads back (runtime/saliency/map_directory.h), optionally with overlays.
#include <cstdio>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/apps/model_files.h"
#include "runtime/io/sequence.h"
#include "runtime/io/text_file.h"
#include "runtime/saliency/source_spec.h"

namespace attslam::cli {

namespace {

// PNG-encodes `image` (JPEG for the .jpg overlays) and writes it atomically: a map file either is complete or
// does not exist, so a run that stops half way leaves only valid maps behind.
Status WriteImage(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(path.extension().string(), image, bytes)) {
    return Status::IoError("cannot encode " + path.string());
  }
  return io::WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// The map as a JET heat map blended half and half over the grey frame: red where people look.
void MakeOverlay(const cv::Mat& grey, const cv::Mat& map, cv::Mat* colour, cv::Mat* frame_bgr, cv::Mat* out) {
  cv::applyColorMap(map, *colour, cv::COLORMAP_JET);
  cv::cvtColor(grey, *frame_bgr, cv::COLOR_GRAY2BGR);
  cv::addWeighted(*frame_bgr, 0.5, *colour, 0.5, 0.0, *out);
}

}  // namespace

CommandText SaliencyCommandText() {
  CommandText t;
  t.name = "saliency";
  t.summary = "write the saliency map of every frame of a sequence (Salient-EuRoC layout)";
  t.usage = "attslam saliency SEQUENCE_DIR --out DIR [--source salnavnet|salnavnet-f32|centre|spectral] [--overlay]";
  t.description =
      "Runs a saliency source over the frames of a EuRoC ASL (or TUM RGB-D, with --config) folder in order, as one\n"
      "clip, and writes OUT/<timestamp_ns>.png: an 8-bit grey map of the frame's size per frame, min-max\n"
      "normalised to 0..255, the layout of the paper's Salient-EuRoC dataset. `attslam run --saliency maps:OUT`\n"
      "reads them back. --overlay also writes OUT/overlay/<timestamp_ns>.jpg, the map as a heat map blended over\n"
      "the frame, for looking at. Maps are written one by one and atomically: a run stopped by bad input keeps\n"
      "the maps of the frames before it.";
  return t;
}

int RunSaliency(const std::vector<std::string>& argv) {
  const CommandText text = SaliencyCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  std::filesystem::path sequence_dir, out, settings, model_dir = DefaultModelDir();
  std::string source_name = "salnavnet";
  bool overlay = false, json = false;
  app.add_option("SEQUENCE_DIR", sequence_dir, "EuRoC ASL or TUM RGB-D folder")->required()->type_name("");
  app.add_option("--out", out, "folder for the maps (created)")->required()->type_name("DIR");
  app.add_option("--source", source_name, "salnavnet (int8), salnavnet-f32, centre or spectral")
      ->type_name("NAME")
      ->capture_default_str();
  app.add_option("--model-dir", model_dir, "folder of salnavnet_lite_{int8,f32}.safetensors")
      ->type_name("DIR")
      ->capture_default_str();
  app.add_option("--config", settings, "ORB-SLAM2 settings file (the intrinsics of a TUM folder)")->type_name("YAML");
  app.add_flag("--overlay", overlay, "also write heat-map overlays to OUT/overlay");
  app.add_flag("--json", json, "print the summary as JSON");
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;
  Result<saliency::SaliencySpec> spec = saliency::SaliencySpec::Parse(source_name);
  if (!spec.ok() || spec->kind == saliency::SaliencyKind::kNone || spec->kind == saliency::SaliencyKind::kMaps) {
    PrintError("saliency", Status::InvalidArgument("--source: expected salnavnet, salnavnet-f32, centre or "
                                                   "spectral, got '" + source_name + "'"));
    return kExitUsage;
  }

  io::OpenSequenceOptions open;
  if (!settings.empty()) open.settings = settings;
  Result<io::Sequence> sequence = io::OpenSequence(sequence_dir, open);
  if (!sequence.ok()) {
    PrintError("saliency", sequence.status());
    return kExitFailure;
  }
  Result<std::unique_ptr<saliency::SaliencySource>> source = saliency::MakeSaliencySource(*spec, model_dir);
  if (!source.ok()) {
    PrintError("saliency", source.status());
    return kExitFailure;
  }
  std::error_code ec;
  std::filesystem::create_directories(overlay ? out / "overlay" : out, ec);
  if (ec) {
    PrintError("saliency", Status::IoError("cannot create " + out.string() + ": " + ec.message()));
    return kExitFailure;
  }

  const std::size_t n = sequence->frames.size();
  ProgressBar bar("saliency", static_cast<long long>(n));
  cv::Mat map, colour, frame_bgr, blended;
  std::size_t written = 0;
  Status failure;
  for (std::size_t i = 0; i < n && failure.ok(); ++i) {
    const TimestampNs stamp = sequence->frames[i].t_ns;
    Result<cv::Mat> image = sequence->LoadImage(i);
    if (!image.ok()) {
      failure = image.status().WithContext("frame " + std::to_string(i) + " (" + std::to_string(stamp) + ")");
      break;
    }
    failure = (*source)->PredictAt(*image, stamp, map);
    if (failure.ok()) failure = WriteImage(out / (std::to_string(stamp) + ".png"), map);
    if (failure.ok() && overlay) {
      MakeOverlay(*image, map, &colour, &frame_bgr, &blended);
      failure = WriteImage(out / "overlay" / (std::to_string(stamp) + ".jpg"), blended);
    }
    if (failure.ok()) ++written;
    bar.Update(static_cast<long long>(i + 1));
  }
  bar.Finish();
  if (json) {
    nlohmann::json j = {{"sequence", sequence_dir.string()}, {"out", out.string()},   {"source", (*source)->name()},
                        {"frames", n},                      {"maps_written", written}, {"overlays", overlay},
                        {"error", failure.ok() ? "" : failure.message()}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%zu of %zu maps (%s) written to %s%s\n", written, n, (*source)->name().c_str(), out.string().c_str(),
                overlay ? ", with overlays" : "");
  }
  if (!failure.ok()) {
    PrintError("saliency", failure);
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace attslam::cli
