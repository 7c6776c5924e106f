#include "runtime/synth/synthesize.h"

#include <chrono>
#include <cmath>

#include "runtime/io/associate.h"
#include "runtime/io/euroc.h"
#include "runtime/io/euroc_writer.h"
#include "runtime/io/image.h"
#include "runtime/io/tum.h"
#include "runtime/synth/default_trajectory.h"

namespace attslam::synth {
namespace {

constexpr TimestampNs kNsPerS = 1'000'000'000;

// Ground truth with gaps longer than this cannot be rendered along: the interpolated motion would be invented.
constexpr TimestampNs kMaxInterpolationGapNs = kNsPerS / 2;

}  // namespace

Status SynthOptions::Validate() const {
  if (out.empty()) return Status::InvalidArgument("--out: must name a folder");
  if (!(noise_sigma >= 0 && noise_sigma < 64)) return Status::InvalidArgument("--noise: must be in [0, 64)");
  if (!(blur_ms >= 0 && blur_ms <= 100)) return Status::InvalidArgument("--blur: exposure must be in [0, 100] ms");
  if (!(start_s >= 0)) return Status::InvalidArgument("--start: must be >= 0 s");
  if (duration_s && !(*duration_s > 0)) return Status::InvalidArgument("--duration: must be > 0 s");
  if (texture_size < 64 || (texture_size & (texture_size - 1)) != 0) {
    return Status::InvalidArgument("texture_size: must be a power of two >= 64");
  }
  ATTSLAM_RETURN_IF_ERROR(scene.Validate());
  return photometric.Validate();
}

Result<FramePlan> PlanFrames(const Trajectory& T_w_b, const CameraCalibration& camera, double start_s,
                             std::optional<double> duration_s, double blur_ms) {
  const std::string src = T_w_b.source.empty() ? "trajectory" : T_w_b.source;
  if (T_w_b.poses.size() < 2) {
    return Status::InvalidArgument(src + ": needs at least 2 poses to render along, has " +
                                   std::to_string(T_w_b.poses.size()));
  }
  for (std::size_t i = 1; i < T_w_b.poses.size(); ++i) {
    if (T_w_b.poses[i].t_ns <= T_w_b.poses[i - 1].t_ns) {
      return Status::InvalidArgument(src + ": timestamps must increase, pose " + std::to_string(i) + " does not");
    }
  }
  if (!(camera.rate_hz > 0)) return Status::InvalidArgument("camera rate_hz: must be > 0 to render at a frame rate");
  const auto period_ns = static_cast<TimestampNs>(std::llround(1e9 / camera.rate_hz));
  const auto half_exposure_ns = static_cast<TimestampNs>(std::llround(blur_ms * 0.5e6));
  const TimestampNs first = T_w_b.poses.front().t_ns, last = T_w_b.poses.back().t_ns;
  const TimestampNs begin = first + static_cast<TimestampNs>(std::llround(start_s * 1e9)) + half_exposure_ns;
  TimestampNs end = last - half_exposure_ns;
  if (duration_s) end = std::min(end, begin + static_cast<TimestampNs>(std::llround(*duration_s * 1e9)));
  if (begin > end) {
    return Status::OutOfRange(src + ": spans " + std::to_string(NsToSeconds(last - first)) +
                              " s, too short for --start " + std::to_string(start_s) + " s plus one frame");
  }
  FramePlan plan;
  const int subsamples = blur_ms > 0 ? std::max(3, static_cast<int>(std::ceil(blur_ms / 2.0)) + 1) : 1;
  for (TimestampNs t = begin; t <= end; t += period_ns) {
    plan.stamps.push_back(t);
    const std::optional<SE3d> T = io::GroundTruthAt(T_w_b, t, kMaxInterpolationGapNs);
    if (!T) {
      return Status::OutOfRange(src + ": no pose within " + std::to_string(NsToSeconds(kMaxInterpolationGapNs)) +
                                " s of frame time " + std::to_string(NsToSeconds(t - first)) + " s (a gap)");
    }
    plan.T_w_b.push_back(*T);
    std::vector<SE3d> samples;
    if (subsamples == 1) {
      samples.push_back(*T * camera.T_b_c);
    } else {
      for (int j = 0; j < subsamples; ++j) {
        const double f = static_cast<double>(j) / (subsamples - 1) - 0.5;  // -0.5 .. 0.5 of the exposure
        const TimestampNs tj = t + static_cast<TimestampNs>(std::llround(f * 2.0 * static_cast<double>(half_exposure_ns)));
        const std::optional<SE3d> Tj = io::GroundTruthAt(T_w_b, tj, kMaxInterpolationGapNs);
        samples.push_back((Tj ? *Tj : *T) * camera.T_b_c);
      }
    }
    plan.T_w_c_samples.push_back(std::move(samples));
  }
  return plan;
}

Result<std::vector<MipTexture>> MakeTextures(const std::optional<std::filesystem::path>& dir, int size,
                                             std::uint64_t seed, int count, bool repeated) {
  std::vector<cv::Mat> images;
  if (dir) {
    ATTSLAM_ASSIGN_OR_RETURN(images, LoadPhotoTextures(*dir, size));
  } else if (repeated) {
    // At 256 texels per metre (the scene's default) a 1024-texel texture spans 4 m: units of 50 cm and 1 m,
    // as bricks, tiles and panels come.
    const RepeatedPattern patterns[] = {RepeatedPattern::kBricks, RepeatedPattern::kTiles, RepeatedPattern::kPanels};
    for (int i = 0; i < 6; ++i) {
      images.push_back(GenerateRepeatedTexture(size, patterns[i % 3], i < 3 ? 8 : 4, seed * 7919 + 100 + i));
    }
    for (int i = 0; i < 2; ++i) images.push_back(GenerateProceduralTexture(size, seed * 7919 + i));
  } else {
    for (int i = 0; i < count; ++i) images.push_back(GenerateProceduralTexture(size, seed * 7919 + i));
  }
  std::vector<MipTexture> textures;
  for (const cv::Mat& img : images) {
    ATTSLAM_ASSIGN_OR_RETURN(MipTexture t, MipTexture::FromImage(img));
    textures.push_back(std::move(t));
  }
  return textures;
}

Result<SynthResult> Synthesize(const SynthOptions& options, const SynthProgressFn& progress) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  CameraCalibration calib = EurocCam0Calibration();
  if (options.sensor) {
    ATTSLAM_ASSIGN_OR_RETURN(calib, io::ReadEurocCameraYaml(*options.sensor));
    if (!(calib.rate_hz > 0)) calib.rate_hz = 20.0;
  }
  ATTSLAM_ASSIGN_OR_RETURN(Camera camera, Camera::Create(calib));

  Trajectory traj;
  if (options.trajectory) {
    ATTSLAM_ASSIGN_OR_RETURN(traj, io::ReadTumTrajectory(*options.trajectory, "body"));
  } else {
    DefaultTrajectoryOptions trajectory_options;
    if (options.realistic) {
      trajectory_options.hand_held_s = kRealisticHandHeldS;
      trajectory_options.still_s = kRealisticStillS;
    }
    traj = DefaultTrajectory(calib.T_b_c, trajectory_options);
  }
  ATTSLAM_ASSIGN_OR_RETURN(FramePlan plan, PlanFrames(traj, calib, options.start_s, options.duration_s, options.blur_ms));

  std::vector<Eigen::Vector3d> positions;
  for (const auto& samples : plan.T_w_c_samples) {
    for (const SE3d& T : samples) positions.push_back(T.translation());
  }
  ATTSLAM_ASSIGN_OR_RETURN(std::vector<MipTexture> textures,
                           MakeTextures(options.textures, options.texture_size, options.seed, 6, options.realistic));
  SceneOptions scene_options = options.scene;
  scene_options.seed = options.seed;
  if (options.realistic) {
    // A hall rather than a small room: walls far beyond the path, a high ceiling and few obstacles, so most of
    // what the camera sees is 5 to 15 m away (as in EuRoC's machine hall) and parallax comes slowly.
    scene_options.wall_margin_m = kRealisticWallMarginM;
    scene_options.ceiling_margin_m = kRealisticCeilingMarginM;
    scene_options.obstacles_per_m2 = kRealisticObstaclesPerM2;
  }
  Result<Scene> scene = Scene::BuildRoom(positions, std::move(textures), scene_options);
  if (!scene.ok()) return scene.status().WithContext(traj.source.empty() ? "trajectory" : traj.source);

  PhotometricOptions photometric = options.photometric;
  photometric.noise_sigma = options.noise_sigma;
  photometric.seed = options.seed;
  if (options.realistic && photometric.exposure_step_amplitude == 0) {
    photometric.exposure_step_amplitude = kRealisticExposureStep;
  }
  ATTSLAM_ASSIGN_OR_RETURN(Renderer renderer, Renderer::Create(camera, photometric));

  io::EurocWriterOptions writer_options;
  writer_options.overwrite = options.overwrite;
  writer_options.comment = "attslam synth: cam0 rendered along " + (traj.source.empty() ? "?" : traj.source);
  ATTSLAM_ASSIGN_OR_RETURN(io::EurocWriter writer, io::EurocWriter::Create(options.out, calib, writer_options));

  SynthResult result;
  result.scene = scene->Describe();
  Trajectory gt_body, gt_cam;
  gt_body.frame = "body";
  gt_cam.frame = "camera";
  cv::Mat image;
  const TimestampNs t_first = traj.poses.front().t_ns;
  double render_s = 0;
  for (std::size_t k = 0; k < plan.stamps.size(); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    renderer.Render(*scene, plan.T_w_c_samples[k], NsToSeconds(plan.stamps[k] - t_first), k, &image);
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ATTSLAM_RETURN_IF_ERROR(writer.AddFrame(plan.stamps[k], image));
    const StampedPose body{plan.stamps[k], plan.T_w_b[k]};
    ATTSLAM_RETURN_IF_ERROR(writer.AddGroundTruth(body));
    gt_body.poses.push_back(body);
    gt_cam.poses.push_back({plan.stamps[k], plan.T_w_b[k] * calib.T_b_c});
    if (progress) progress(k + 1, plan.stamps.size());
  }
  ATTSLAM_RETURN_IF_ERROR(io::WriteTumTrajectory(writer.staging() / "groundtruth_body.txt", gt_body));
  ATTSLAM_RETURN_IF_ERROR(io::WriteTumTrajectory(writer.staging() / "groundtruth_cam0.txt", gt_cam));
  ATTSLAM_RETURN_IF_ERROR(writer.Commit());
  result.frames = plan.stamps.size();
  result.duration_s = NsToSeconds(plan.stamps.back() - plan.stamps.front());
  result.render_seconds = render_s;
  return result;
}

}  // namespace attslam::synth
