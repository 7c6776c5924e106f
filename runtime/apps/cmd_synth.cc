// `attslam synth`: render a EuRoC-format sequence with exact ground truth (runtime/synth/synthesize.h).
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/synth/synthesize.h"

namespace attslam::cli {

CommandText SynthCommandText() {
  CommandText t;
  t.name = "synth";
  t.summary = "render a synthetic EuRoC-format sequence with exact ground truth";
  t.usage =
      "attslam synth [--trajectory TUM] [--sensor sensor.yaml] [--out DIR] [--textures DIR] [--seed N] "
      "[--noise SIGMA] [--blur EXPOSURE_MS] [--start S] [--duration S] [--realistic]";
  t.description =
      "Renders 8-bit grey frames at the camera's rate (EuRoC cam0: 752x480, 20 Hz, radial-tangential) along a\n"
      "body-frame trajectory, inside a room with textured boxes and pillars kept clear of the path, and writes the\n"
      "EuRoC ASL layout (mav0/cam0, mav0/state_groundtruth_estimate0) plus groundtruth_body.txt and\n"
      "groundtruth_cam0.txt (TUM). Without --trajectory it flies the built-in 60 s default. Output is\n"
      "deterministic for a seed. The folder appears only when the sequence is complete.";
  return t;
}

int RunSynth(const std::vector<std::string>& argv) {
  const CommandText text = SynthCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  synth::SynthOptions o;
  long long seed = static_cast<long long>(o.seed);
  bool json = false;
  app.add_option("--trajectory", o.trajectory, "body-frame trajectory to fly (e.g. euroc_gt/V1_01_easy.txt)")
      ->type_name("TUM");
  app.add_option("--sensor", o.sensor, "EuRoC sensor.yaml of the camera (intrinsics, distortion, rate, T_BS)")
      ->type_name("YAML");
  app.add_option("--out", o.out, "sequence folder to create")->type_name("DIR")->capture_default_str();
  app.add_option("--textures", o.textures, "photographs to texture the scene with; procedural textures otherwise")
      ->type_name("DIR");
  app.add_option("--seed", seed, "seed of the scene layout, textures and noise")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_option("--noise", o.noise_sigma, "Gaussian sensor noise, grey levels")
      ->type_name("SIGMA")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--blur", o.blur_ms, "motion blur over this exposure time")
      ->type_name("EXPOSURE_MS")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--start", o.start_s, "start this many seconds into the trajectory")
      ->type_name("S")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--duration", o.duration_s, "render this many seconds (default: to the end)")
      ->type_name("S")
      ->check(ExpectNumber());
  app.add_flag("--realistic", o.realistic,
               "repeated procedural textures (bricks, tiles, panels), auto-exposure steps, a hand-held start on the "
               "built-in trajectory; with noise 3 and blur 6 ms unless --noise / --blur say otherwise");
  app.add_flag("--overwrite", o.overwrite, "replace OUT if it exists");
  app.add_flag("--json", json, "print the summary as JSON");
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;
  if (seed < 0) {
    PrintError("synth", Status::InvalidArgument("--seed: must be >= 0"));
    return kExitUsage;
  }
  o.seed = static_cast<std::uint64_t>(seed);
  if (o.realistic) {
    if (app.count("--noise") == 0) o.noise_sigma = synth::kRealisticNoiseSigma;
    if (app.count("--blur") == 0) o.blur_ms = synth::kRealisticBlurMs;
  }
  if (Status st = o.Validate(); !st.ok()) {
    PrintError("synth", st);
    return kExitUsage;
  }

  std::unique_ptr<ProgressBar> progress;
  Result<synth::SynthResult> r = synth::Synthesize(o, [&](std::size_t done, std::size_t total) {
    if (!progress) progress = std::make_unique<ProgressBar>("rendering", static_cast<long long>(total));
    progress->Update(static_cast<long long>(done));
  });
  if (progress) progress->Finish();
  if (!r.ok()) {
    PrintError("synth", r.status());
    return kExitFailure;
  }
  const double fps = r->render_seconds > 0 ? static_cast<double>(r->frames) / r->render_seconds : 0.0;
  if (json) {
    nlohmann::json j;
    j["out"] = o.out.string();
    j["frames"] = r->frames;
    j["duration_s"] = r->duration_s;
    j["render_seconds"] = r->render_seconds;
    j["render_fps"] = fps;
    j["scene"] = r->scene;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("wrote %zu frames (%.2f s) to %s\nscene: %s\nrendering: %.1f frames/s\n", r->frames, r->duration_s,
                o.out.string().c_str(), r->scene.c_str(), fps);
  }
  return kExitOk;
}

}  // namespace attslam::cli
