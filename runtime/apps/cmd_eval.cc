// `attslam eval`: ATE, RPE and the SE(3) log RMSE of an estimated trajectory against its ground truth
// (runtime/eval: association, Umeyama alignment, metrics). Human-readable table by default, --json for scripts.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/eval/evaluate.h"
#include "runtime/io/euroc.h"
#include "runtime/io/kitti.h"
#include "runtime/io/tum.h"

namespace attslam::cli {
namespace {

namespace fs = std::filesystem;

enum class Format { kTum, kKitti, kEuroc };

Result<Format> ParseFormat(std::string_view s) {
  if (s == "tum") return Format::kTum;
  if (s == "kitti") return Format::kKitti;
  if (s == "euroc") return Format::kEuroc;
  return Status::InvalidArgument("--format: expected tum, kitti or euroc, got '" + std::string(s) + "'");
}

std::string_view FormatName(Format f) {
  switch (f) {
    case Format::kTum:
      return "tum";
    case Format::kKitti:
      return "kitti";
    case Format::kEuroc:
      return "euroc";
  }
  return "?";
}

// The command line as given; ParseRequest checks it and turns it into an EvalRequest.
struct EvalArgs {
  std::string gt, est;
  std::string format = "tum";
  std::string align = "sim3";
  std::optional<std::string> pairing;  // by the format when absent
  double max_dt_s = eval::kDefaultMaxDtS;
  std::optional<fs::path> gt_to_camera;
  double delta = 1.0;
  std::string delta_unit = "frames";
  bool json = false;
};

void AddOptions(CLI::App& app, EvalArgs& a) {
  app.add_option("--gt", a.gt, "ground-truth trajectory")->type_name("FILE");
  app.add_option("--est", a.est, "estimated trajectory")->type_name("FILE");
  app.add_option("--format", a.format, "tum | kitti | euroc")->type_name("F")->capture_default_str();
  app.add_option("--align", a.align, "none | se3 | sim3")->type_name("A")->capture_default_str();
  app.add_option("--pairing", a.pairing, "time | index (default: index for kitti, time otherwise)")->type_name("P");
  app.add_option("--max-dt", a.max_dt_s, "largest |t_est - t_gt| paired by time, seconds")
      ->type_name("S")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--gt-to-camera", a.gt_to_camera,
                 "convert body ground truth to the camera of this EuRoC sensor.yaml (T_BS)")
      ->type_name("YAML");
  app.add_option("--delta", a.delta, "RPE step, in --delta-unit")
      ->type_name("N")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--delta-unit", a.delta_unit, "frames | m (path length along the ground truth)")
      ->type_name("U")
      ->capture_default_str();
  app.add_flag("--json", a.json, "print one JSON object instead of the table");
}

struct EvalRequest {
  fs::path gt_path, est_path;
  Format format = Format::kTum;
  std::optional<fs::path> gt_to_camera;  // sensor.yaml holding T_BS
  eval::EvalOptions options;
  bool json = false;
};

// The eval library names its fields as "align: ...", "max_dt: ..."; say them as the options they came from.
Status AsOption(const Status& st) {
  std::string m = st.message();
  if (m.rfind("max_dt", 0) == 0) m.replace(0, 6, "max-dt");
  return Status::InvalidArgument("--" + m);
}

// Everything that is wrong with the command line itself (exit code kExitUsage).
Result<EvalRequest> ParseRequest(const EvalArgs& a) {
  EvalRequest r;
  if (a.gt.empty()) return Status::InvalidArgument("--gt FILE is required");
  if (a.est.empty()) return Status::InvalidArgument("--est FILE is required");
  r.gt_path = a.gt;
  r.est_path = a.est;
  ATTSLAM_ASSIGN_OR_RETURN(r.format, ParseFormat(a.format));
  r.gt_to_camera = a.gt_to_camera;
  r.json = a.json;

  eval::EvalOptions& o = r.options;
  Result<eval::Alignment> align = eval::ParseAlignment(a.align);
  if (!align.ok()) return AsOption(align.status());
  o.alignment = *align;
  // KITTI pose files carry no stamps: pair them line by line unless told otherwise.
  Result<eval::Pairing> pairing = eval::ParsePairing(a.pairing.value_or(r.format == Format::kKitti ? "index" : "time"));
  if (!pairing.ok()) return AsOption(pairing.status());
  o.pairing = *pairing;
  o.max_dt_s = a.max_dt_s;
  o.rpe.delta = a.delta;
  Result<eval::DeltaUnit> unit = eval::ParseDeltaUnit(a.delta_unit);
  if (!unit.ok()) return AsOption(unit.status());
  o.rpe.unit = *unit;
  if (Status st = o.Validate(); !st.ok()) return AsOption(st);
  return r;
}

Result<Trajectory> ReadGroundTruth(const EvalRequest& r) {
  switch (r.format) {
    case Format::kTum:
      return io::ReadTumTrajectory(r.gt_path);
    case Format::kKitti:
      return io::ReadKittiPoses(r.gt_path);
    case Format::kEuroc: {
      // The state_groundtruth csv, or a sequence folder that holds one.
      std::error_code ec;
      fs::path csv = r.gt_path;
      if (fs::is_directory(csv, ec)) {
        ATTSLAM_ASSIGN_OR_RETURN(fs::path mav0, io::FindEurocMav0(csv));
        csv = mav0 / "state_groundtruth_estimate0" / "data.csv";
      }
      return io::ReadEurocGroundTruth(csv);
    }
  }
  return Status::Internal("unknown format");
}

Result<Trajectory> ReadEstimate(const EvalRequest& r) {
  if (r.format == Format::kKitti) return io::ReadKittiPoses(r.est_path);
  return io::ReadTumTrajectory(r.est_path);  // EuRoC runs write their estimates as TUM files
}

// The files and the options that depend on them (exit code kExitFailure on error).
Result<std::pair<Trajectory, Trajectory>> LoadInputs(EvalRequest& r) {
  Result<Trajectory> gt = ReadGroundTruth(r);
  if (!gt.ok()) return gt.status().WithContext("reading the ground truth");
  Result<Trajectory> est = ReadEstimate(r);
  if (!est.ok()) return est.status().WithContext("reading the estimate");
  if (r.gt_to_camera) {
    if (gt->frame == "camera") {
      return Status::InvalidArgument("--gt-to-camera: the ground truth " + r.gt_path.string() +
                                     " already holds camera poses (" + std::string(FormatName(r.format)) +
                                     " format); the option converts body (IMU) poses");
    }
    Result<CameraCalibration> cam = io::ReadEurocCameraYaml(*r.gt_to_camera);
    if (!cam.ok()) return cam.status().WithContext("--gt-to-camera");
    r.options.gt_T_b_c = cam->T_b_c;
  }
  return std::make_pair(std::move(*gt), std::move(*est));
}

// Angles are computed in radians and shown in degrees; every field but sse scales linearly.
eval::ErrorStats ToDegrees(const eval::ErrorStats& s) {
  constexpr double k = 180.0 / std::numbers::pi;
  eval::ErrorStats d = s;
  d.rmse *= k;
  d.mean *= k;
  d.median *= k;
  d.std *= k;
  d.min *= k;
  d.max *= k;
  d.sse *= k * k;
  return d;
}

nlohmann::json StatsJson(const eval::ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"count", s.count}};
}

nlohmann::json ReportJson(const EvalRequest& r, const Trajectory& gt, const Trajectory& est,
                          const eval::EvalReport& rep) {
  const Sim3d& S = rep.alignment.S_gt_est;
  const Eigen::Quaterniond& q = S.unit_quaternion();
  const Eigen::Vector3d& t = S.translation();
  nlohmann::json j;
  j["gt"] = r.gt_path.string();
  j["est"] = r.est_path.string();
  j["format"] = FormatName(r.format);
  j["gt_poses"] = gt.size();
  j["est_poses"] = est.size();
  j["gt_frame"] = rep.gt_converted_to_camera ? "camera" : gt.frame;
  if (r.gt_to_camera) j["gt_to_camera"] = r.gt_to_camera->string();
  j["pairing"] = eval::PairingName(r.options.pairing);
  if (r.options.pairing == eval::Pairing::kByTime) j["max_dt_s"] = r.options.max_dt_s;
  j["pairs"] = rep.association.size();
  j["max_abs_dt_s"] = rep.association.max_abs_dt_s;
  j["alignment"] = {{"type", eval::AlignmentName(rep.alignment.alignment)},
                    {"scale", rep.alignment.scale},
                    {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}},
                    {"translation", {t.x(), t.y(), t.z()}}};
  j["ate_m"] = StatsJson(rep.ate.translation);
  j["rpe"] = {{"delta", r.options.rpe.delta},
              {"delta_unit", eval::DeltaUnitName(r.options.rpe.unit)},
              {"pairs", rep.rpe.pairs.size()},
              {"translation_m", StatsJson(rep.rpe.translation)},
              {"rotation_deg", StatsJson(ToDegrees(rep.rpe.rotation))}};
  j["se3_log"] = {{"rmse", rep.log_error.rmse},
                  {"rms_translation", rep.log_error.rms_translation},
                  {"rms_rotation_rad", rep.log_error.rms_rotation},
                  {"count", rep.log_error.count}};
  return j;
}

void PrintStatsRow(const char* label, const eval::ErrorStats& s) {
  std::printf("%-15s %11.6f %11.6f %11.6f %11.6f %11.6f %11.6f %7zu\n", label, s.rmse, s.mean, s.median, s.std, s.min,
              s.max, s.count);
}

void PrintHuman(const EvalRequest& r, const Trajectory& gt, const Trajectory& est, const eval::EvalReport& rep) {
  std::printf("ground truth : %s (%zu poses, %s)\n", r.gt_path.string().c_str(), gt.size(),
              rep.gt_converted_to_camera ? "body -> camera with T_BS" : gt.frame.c_str());
  std::printf("estimate     : %s (%zu poses)\n", r.est_path.string().c_str(), est.size());
  if (r.options.pairing == eval::Pairing::kByTime) {
    std::printf("pairs        : %zu by time (max_dt %g s, largest |dt| %.6f s)\n", rep.association.size(),
                r.options.max_dt_s, rep.association.max_abs_dt_s);
  } else {
    std::printf("pairs        : %zu by index\n", rep.association.size());
  }
  std::printf("alignment    : %s", std::string(eval::AlignmentName(rep.alignment.alignment)).c_str());
  if (rep.alignment.alignment == eval::Alignment::kSim3) std::printf(", scale %.7f", rep.alignment.scale);
  std::printf("\n\n%-15s %11s %11s %11s %11s %11s %11s %7s\n", "", "rmse", "mean", "median", "std", "min", "max",
              "count");
  PrintStatsRow("ATE [m]", rep.ate.translation);
  char rpe_label[64];
  std::snprintf(rpe_label, sizeof(rpe_label), "RPE [m]/%g%s", r.options.rpe.delta,
                r.options.rpe.unit == eval::DeltaUnit::kMetres ? "m" : "f");
  PrintStatsRow(rpe_label, rep.rpe.translation);
  PrintStatsRow("RPE [deg]", ToDegrees(rep.rpe.rotation));
  std::printf("\nSE(3) log RMSE (no alignment): %.7f over %zu pairs (translation %.7f, rotation %.7f rad)\n",
              rep.log_error.rmse, rep.log_error.count, rep.log_error.rms_translation, rep.log_error.rms_rotation);
}

}  // namespace

CommandText EvalCommandText() {
  CommandText t;
  t.name = "eval";
  t.summary = "evaluate a trajectory against ground truth: ATE, RPE, SE(3) log RMSE";
  t.usage = "attslam eval --gt FILE --est FILE [options]";
  t.description =
      "Pairs the estimate's poses with the ground truth's (by time: nearest within --max-dt, one-to-one; or by\n"
      "line index, the default for KITTI), aligns the estimate's positions onto the ground truth (Umeyama:\n"
      "se3 = rotation + translation, sim3 = with scale, for monocular runs) and reports the absolute trajectory\n"
      "error (ATE, translation after alignment), the relative pose error over --delta frames or metres of\n"
      "ground-truth path (RPE, translation and rotation), and the RMSE of the SE(3) log error without alignment.\n"
      "Formats: tum (both files TUM), kitti (both KITTI 3x4 pose files), euroc (ground truth an EuRoC\n"
      "state_groundtruth_estimate0/data.csv or its sequence folder, estimate TUM). --gt-to-camera moves a\n"
      "body-frame ground truth to the camera with the T_BS of a EuRoC sensor.yaml: T_w_c = T_w_b * T_b_c.";
  return t;
}

int RunEval(const std::vector<std::string>& argv) {
  const CommandText text = EvalCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  EvalArgs args;
  AddOptions(app, args);
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;
  Result<EvalRequest> req = ParseRequest(args);
  if (!req.ok()) {
    PrintError("eval", req.status());
    return kExitUsage;
  }
  Result<std::pair<Trajectory, Trajectory>> inputs = LoadInputs(*req);
  if (!inputs.ok()) {
    PrintError("eval", inputs.status());
    return kExitFailure;
  }
  const auto& [gt, est] = *inputs;
  Result<eval::EvalReport> report = eval::Evaluate(gt, est, req->options);
  if (!report.ok()) {
    PrintError("eval", report.status());
    return kExitFailure;
  }
  if (req->json) {
    std::printf("%s\n", ReportJson(*req, gt, est, *report).dump(2).c_str());
  } else {
    PrintHuman(*req, gt, est, *report);
  }
  return kExitOk;
}

}  // namespace attslam::cli
