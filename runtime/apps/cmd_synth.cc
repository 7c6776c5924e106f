// `attslam synth`: render a EuRoC-format sequence with exact ground truth (runtime/synth/synthesize.h).
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/synth/synthesize.h"

namespace attslam::cli {

CommandSpec SynthCommandSpec() {
  CommandSpec s;
  s.name = "synth";
  s.summary = "render a synthetic EuRoC-format sequence with exact ground truth";
  s.usage =
      "attslam synth [--trajectory TUM] [--sensor sensor.yaml] [--out DIR] [--textures DIR] [--seed N] "
      "[--noise SIGMA] [--blur EXPOSURE_MS] [--start S] [--duration S]";
  s.description =
      "Renders 8-bit grey frames at the camera's rate (EuRoC cam0: 752x480, 20 Hz, radial-tangential) along a\n"
      "body-frame trajectory, inside a room with textured boxes and pillars kept clear of the path, and writes the\n"
      "EuRoC ASL layout (mav0/cam0, mav0/state_groundtruth_estimate0) plus groundtruth_body.txt and\n"
      "groundtruth_cam0.txt (TUM). Without --trajectory it flies the built-in 60 s default. Output is\n"
      "deterministic for a seed. The folder appears only when the sequence is complete.";
  s.options = {
      {"trajectory", "TUM", "body-frame trajectory to fly (e.g. euroc_gt/V1_01_easy.txt)", ""},
      {"sensor", "YAML", "EuRoC sensor.yaml of the camera (intrinsics, distortion, rate, T_BS)", ""},
      {"out", "DIR", "sequence folder to create", "synth_sequence"},
      {"textures", "DIR", "photographs to texture the scene with; procedural textures otherwise", ""},
      {"seed", "N", "seed of the scene layout, textures and noise", "1"},
      {"noise", "SIGMA", "Gaussian sensor noise, grey levels", "2"},
      {"blur", "EXPOSURE_MS", "motion blur over this exposure time", "0"},
      {"start", "S", "start this many seconds into the trajectory", "0"},
      {"duration", "S", "render this many seconds (default: to the end)", ""},
      {"overwrite", "", "replace OUT if it exists", ""},
      {"json", "", "print the summary as JSON", ""},
  };
  return s;
}

int RunSynth(const ArgList& args) {
  synth::SynthOptions o;
  if (auto v = args.Get("trajectory")) o.trajectory = *v;
  if (auto v = args.Get("sensor")) o.sensor = *v;
  if (auto v = args.Get("textures")) o.textures = *v;
  o.out = args.GetOr("out", "synth_sequence");
  o.overwrite = args.Has("overwrite");
  Result<long long> seed = args.GetInt("seed", 1);
  Result<double> noise = args.GetDouble("noise", 2.0);
  Result<double> blur = args.GetDouble("blur", 0.0);
  Result<double> start = args.GetDouble("start", 0.0);
  Result<double> duration = args.GetDouble("duration", -1.0);
  for (const Status* st : {&seed.status(), &noise.status(), &blur.status(), &start.status(), &duration.status()}) {
    if (!st->ok()) {
      PrintError("synth", *st);
      return kExitUsage;
    }
  }
  if (*seed < 0) {
    PrintError("synth", Status::InvalidArgument("--seed: must be >= 0"));
    return kExitUsage;
  }
  o.seed = static_cast<std::uint64_t>(*seed);
  o.noise_sigma = *noise;
  o.blur_ms = *blur;
  o.start_s = *start;
  if (args.Has("duration")) o.duration_s = *duration;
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
  if (args.Has("json")) {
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
