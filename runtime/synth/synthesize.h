// `attslam synth`: a monocular EuRoC-format sequence with exact ground truth, rendered along a trajectory.
//
// Output (EuRoC ASL layout, readable by io::ReadEuroc):
//   OUT/mav0/cam0/data/<ns>.png, data.csv, sensor.yaml     752x480 grey at 20 Hz (the calibration's size/rate)
//   OUT/mav0/state_groundtruth_estimate0/data.csv         body frame T_w_b at every frame stamp
//   OUT/groundtruth_body.txt, OUT/groundtruth_cam0.txt    the same in TUM format, body and camera frame
// The camera pose of a frame is exactly T_w_b * T_BS: the render pose.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>

#include "kernels/common/status.h"
#include "runtime/core/calibration.h"
#include "runtime/core/trajectory.h"
#include "runtime/synth/renderer.h"
#include "runtime/synth/scene.h"

namespace attslam::synth {

struct SynthOptions {
  std::optional<std::filesystem::path> trajectory;  // TUM, body frame; the built-in flight when absent
  std::optional<std::filesystem::path> sensor;      // EuRoC sensor.yaml; EurocCam0Calibration() when absent
  std::filesystem::path out = "synth_sequence";
  std::optional<std::filesystem::path> textures;    // photographs; procedural textures when absent
  std::uint64_t seed = 1;
  double noise_sigma = 2.0;   // grey levels
  double blur_ms = 0.0;       // exposure over which motion blurs; 0 = none
  double start_s = 0.0;       // offset into the trajectory
  std::optional<double> duration_s;  // to the end of the trajectory when absent
  bool overwrite = false;
  // A scene as a user's first flight meets it (`attslam synth --realistic`, and the built-in sequence of
  // `attslam run`): procedural repeated textures (bricks, tiles, panels; where monocular SLAM mismatches), auto-
  // exposure steps on top of the slow brightness change, a hall (far walls, high ceiling, few obstacles) instead of
  // a room, and, on the built-in trajectory, a hand-held start
  // (RealisticHandHeldS of shaking, RealisticStillS standing still, then the take-off). Noise and blur stay as set:
  // UseRealistic() also sets the realistic ones, kRealisticNoiseSigma and kRealisticBlurMs.
  bool realistic = false;
  int texture_size = 1024;    // texels, power of two
  SceneOptions scene;
  PhotometricOptions photometric;  // noise_sigma and seed are taken from the fields above

  Status Validate() const;
};

inline constexpr double kRealisticNoiseSigma = 3.0;  // grey levels
inline constexpr double kRealisticBlurMs = 6.0;       // exposure, ms
inline constexpr double kRealisticHandHeldS = 5.0;
inline constexpr double kRealisticStillS = 4.0;
inline constexpr double kRealisticExposureStep = 0.25;
inline constexpr double kRealisticWallMarginM = 7.0;
inline constexpr double kRealisticCeilingMarginM = 3.0;
inline constexpr double kRealisticObstaclesPerM2 = 0.08;

// The whole realistic flight: realistic = true with noise kRealisticNoiseSigma and blur kRealisticBlurMs (what
// `attslam run` renders as its built-in sequence, and `attslam synth --realistic` without --noise / --blur).
inline void UseRealistic(SynthOptions* o) {
  o->realistic = true;
  o->noise_sigma = kRealisticNoiseSigma;
  o->blur_ms = kRealisticBlurMs;
}

struct SynthResult {
  std::size_t frames = 0;
  double duration_s = 0;
  double render_seconds = 0;  // time spent rendering (excluding PNG encoding and writing)
  std::string scene;          // Scene::Describe()
};

using SynthProgressFn = std::function<void(std::size_t done, std::size_t total)>;

// Renders and writes the sequence. On any error nothing is left at options.out that looks like a sequence.
Result<SynthResult> Synthesize(const SynthOptions& options, const SynthProgressFn& progress = {});

// The pieces, for tests and benchmarks -------------------------------------------------------------------------

// Camera poses at the frame stamps: stamps every 1/rate from trajectory start + start_s for duration_s, where the
// exposure [t - blur/2, t + blur/2] lies within the trajectory. Interpolates T_w_b (slerp + lerp) and maps to
// the camera with T_b_c. Errors: fewer than 2 poses, a span too short for one frame.
struct FramePlan {
  std::vector<TimestampNs> stamps;
  std::vector<SE3d> T_w_b;                     // at the stamps
  std::vector<std::vector<SE3d>> T_w_c_samples;  // per frame: one pose, or the sub-poses over the exposure
};
Result<FramePlan> PlanFrames(const Trajectory& T_w_b, const CameraCalibration& camera, double start_s,
                             std::optional<double> duration_s, double blur_ms);

// Textures for a scene: photographs from `dir`, or `count` procedural ones; with `repeated`, the procedural set is
// the three repeated patterns at two unit sizes (texture.h) and two free ones. Mip-mapped.
Result<std::vector<MipTexture>> MakeTextures(const std::optional<std::filesystem::path>& dir, int size,
                                             std::uint64_t seed, int count = 6, bool repeated = false);

}  // namespace attslam::synth
