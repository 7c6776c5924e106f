// `attslam eval`: ATE, RPE and the SE(3) log RMSE of an estimated trajectory against its ground truth
// (runtime/eval: association, Umeyama alignment, metrics). Human-readable table by default, --json for scripts.
//
// It reads real files as evo does: rows in file order with repeated or unsorted stamps (io::StampOrder::
// kAsWritten; a warning per file says how many), paired by evo's nearest-row rule (eval/association.h), and the
// format of each file detected from its content unless --format names it.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/eval/evaluate.h"
#include "runtime/io/euroc.h"
#include "runtime/io/kitti.h"
#include "runtime/io/text_file.h"
#include "runtime/io/tum.h"

namespace attslam::cli {
namespace {

namespace fs = std::filesystem;

// kAuto is only ever the requested format: each file's own format is detected (DetectFormat) to one of the others.
enum class Format { kAuto, kTum, kKitti, kEuroc };

Result<Format> ParseFormat(std::string_view s) {
  if (s == "auto") return Format::kAuto;
  if (s == "tum") return Format::kTum;
  if (s == "kitti") return Format::kKitti;
  if (s == "euroc") return Format::kEuroc;
  return Status::InvalidArgument("--format: expected auto, tum, kitti or euroc, got '" + std::string(s) + "'");
}

std::string_view FormatName(Format f) {
  switch (f) {
    case Format::kAuto:
      return "auto";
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
  std::string format = "auto";
  std::string align = "sim3";
  std::optional<std::string> pairing;  // by the format when absent
  double max_dt_s = eval::kDefaultMaxDtS;
  double offset_s = 0;
  std::optional<fs::path> gt_to_camera;
  double delta = 1.0;
  std::string delta_unit = "frames";
  double scale_windows_s = 0;  // 0: off
  double scale_min_path_m = 1;
  bool json = false;
};

void AddOptions(CLI::App& app, EvalArgs& a) {
  app.add_option("--gt", a.gt, "ground-truth trajectory")->type_name("FILE");
  app.add_option("--est", a.est, "estimated trajectory")->type_name("FILE");
  app.add_option("--format", a.format, "auto | tum | kitti | euroc (auto: detected per file from its content)")
      ->type_name("F")
      ->capture_default_str();
  app.add_option("--align", a.align, "none | se3 | sim3")->type_name("A")->capture_default_str();
  app.add_option("--pairing", a.pairing, "time | index (default: index for kitti, time otherwise)")->type_name("P");
  app.add_option("--max-dt,--max-diff", a.max_dt_s, "largest |t_est + offset - t_gt| paired by time, seconds")
      ->type_name("S")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--offset", a.offset_s, "seconds added to the estimate's stamps before pairing by time")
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
  app.add_option("--scale-windows", a.scale_windows_s,
                 "also fit a Sim(3) per window of S seconds (sliding by S/2) and report max/min of their scales: "
                 "the scale drift of a monocular run (0: off)")
      ->type_name("S")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--scale-min-path", a.scale_min_path_m,
                 "a scale window counts only with this much ground-truth path, metres")
      ->type_name("M")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_flag("--json", a.json, "print one JSON object instead of the table");
}

struct EvalRequest {
  fs::path gt_path, est_path;
  Format format = Format::kAuto;         // as requested; the files' own formats are in Inputs
  std::optional<eval::Pairing> pairing;  // --pairing; absent: by the files' formats (LoadInputs)
  std::optional<fs::path> gt_to_camera;  // sensor.yaml holding T_BS
  eval::EvalOptions options;             // options.pairing is set by LoadInputs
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
  if (a.pairing) {
    Result<eval::Pairing> pairing = eval::ParsePairing(*a.pairing);
    if (!pairing.ok()) return AsOption(pairing.status());
    r.pairing = *pairing;
    if (*pairing == eval::Pairing::kByIndex && a.offset_s != 0) {
      return Status::InvalidArgument("--offset: applies to pairing by time, not with --pairing index");
    }
  }
  o.max_dt_s = a.max_dt_s;
  o.offset_s = a.offset_s;
  o.rpe.delta = a.delta;
  Result<eval::DeltaUnit> unit = eval::ParseDeltaUnit(a.delta_unit);
  if (!unit.ok()) return AsOption(unit.status());
  o.rpe.unit = *unit;
  if (a.scale_windows_s < 0) return Status::InvalidArgument("--scale-windows: expected >= 0 s (0: off)");
  if (a.scale_windows_s > 0) {
    if (o.alignment != eval::Alignment::kSim3) {
      return Status::InvalidArgument("--scale-windows: needs --align sim3 (the scale is what it measures)");
    }
    eval::ScaleDriftOptions w;
    w.window_s = a.scale_windows_s;
    w.step_s = a.scale_windows_s / 2;
    w.min_path_m = a.scale_min_path_m;
    o.scale_windows = w;
  }
  if (Status st = o.Validate(); !st.ok()) return AsOption(st);
  return r;
}

// What the first data line of a trajectory file says about its format (the rules of `--format auto`):
//   the first non-blank line is a '#' header naming "timestamp" and "p_RS_R_x" -> EuRoC csv (the ground truth's
//     state_groundtruth_estimate0/data.csv, 17 columns, or an estimate "#timestamp [ns], p_RS_R_x [m], ...,
//     q_RS_w [], ...", 8 columns: ns stamps, position, quaternion w first);
//   otherwise, '#' comment lines skipped, the first row of 8 numbers -> TUM, of 12 numbers -> KITTI;
//   anything else is a parse error at that line naming the formats tried.
// Only that one line is looked at: the reader of the detected format then checks every row.
Result<Format> DetectFileFormat(const io::TextFile& file) {
  bool first = true;
  for (const io::TextLine& line : file.lines()) {
    const std::string_view text = io::Trim(line.text);
    if (text.empty()) continue;
    if (text.front() == '#') {
      if (first && text.find("timestamp") != std::string_view::npos &&
          text.find("p_RS_R_x") != std::string_view::npos) {
        return Format::kEuroc;
      }
      first = false;
      continue;
    }
    first = false;
    const std::vector<std::string_view> f = io::SplitFields(io::StripComment(text));
    std::string problem;
    for (std::size_t i = 0; i < f.size() && problem.empty(); ++i) {
      if (!io::ParseDouble(f[i]))
        problem = "field " + std::to_string(i + 1) + " '" + std::string(f[i]) + "' is not a number";
    }
    if (problem.empty() && f.size() == 8) return Format::kTum;
    if (problem.empty() && f.size() == 12) return Format::kKitti;
    if (problem.empty()) problem = std::to_string(f.size()) + " numbers";
    return file.ErrorAt(line.number,
                        "cannot tell the trajectory format: tried EuRoC csv (a first line '#timestamp [ns], "
                        "p_RS_R_x [m], ...'), TUM (8 numbers 't tx ty tz qx qy qz qw') and KITTI (12 numbers, a "
                        "3x4 [R|t]); found " +
                            problem + " (--format names the format)");
  }
  return file.Error("no poses (empty trajectory), so no format to detect");
}

// A folder is a EuRoC sequence (ground truth only); a file is detected by its content.
Result<Format> DetectFormat(const fs::path& path, bool ground_truth) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (ground_truth) return Format::kEuroc;
    return Status::InvalidArgument(path.string() +
                                   ": is a folder; the estimate must be a trajectory file (TUM, KITTI or EuRoC csv)");
  }
  ATTSLAM_ASSIGN_OR_RETURN(const io::TextFile file, io::TextFile::Read(path));
  return DetectFileFormat(file);
}

// Rows as written (repeated and unsorted stamps kept, in file order) for the TUM and EuRoC readers; KITTI files
// carry no stamps, so their index stamps are sorted anyway.
Result<Trajectory> ReadTrajectory(const fs::path& path, Format format) {
  switch (format) {
    case Format::kTum:
      return io::ReadTumTrajectory(path, "unknown", io::StampOrder::kAsWritten);
    case Format::kKitti:
      return io::ReadKittiPoses(path);
    case Format::kEuroc: {
      // The state_groundtruth csv (or an estimate in its layout), or a sequence folder that holds one.
      std::error_code ec;
      fs::path csv = path;
      if (fs::is_directory(csv, ec)) {
        ATTSLAM_ASSIGN_OR_RETURN(fs::path mav0, io::FindEurocMav0(csv));
        csv = mav0 / "state_groundtruth_estimate0" / "data.csv";
      }
      return io::ReadEurocGroundTruth(csv, io::StampOrder::kAsWritten);
    }
    case Format::kAuto:
      break;
  }
  return Status::Internal("ReadTrajectory: the format must be known");
}

struct Inputs {
  Trajectory gt, est;
  Format gt_format = Format::kTum, est_format = Format::kTum;
};

// The files and the options that depend on them (exit code kExitFailure on error).
Result<Inputs> LoadInputs(EvalRequest& r) {
  Inputs in;
  if (r.format == Format::kAuto) {
    Result<Format> gt_format = DetectFormat(r.gt_path, true);
    if (!gt_format.ok()) return gt_format.status().WithContext("reading the ground truth");
    Result<Format> est_format = DetectFormat(r.est_path, false);
    if (!est_format.ok()) return est_format.status().WithContext("reading the estimate");
    in.gt_format = *gt_format;
    in.est_format = *est_format;
  } else {
    // Explicit choices as before: euroc means a EuRoC ground truth and a TUM estimate (as `attslam run` writes).
    in.gt_format = r.format;
    in.est_format = r.format == Format::kKitti ? Format::kKitti : Format::kTum;
  }
  Result<Trajectory> gt = ReadTrajectory(r.gt_path, in.gt_format);
  if (!gt.ok()) return gt.status().WithContext("reading the ground truth");
  Result<Trajectory> est = ReadTrajectory(r.est_path, in.est_format);
  if (!est.ok()) return est.status().WithContext("reading the estimate");
  in.gt = std::move(*gt);
  in.est = std::move(*est);

  // KITTI pose files carry no stamps (a KITTI file's are its line indices): pair line by line unless told otherwise.
  const bool kitti = in.gt_format == Format::kKitti || in.est_format == Format::kKitti;
  r.options.pairing = r.pairing.value_or(kitti ? eval::Pairing::kByIndex : eval::Pairing::kByTime);
  if (r.options.pairing == eval::Pairing::kByIndex && r.options.offset_s != 0) {
    return Status::InvalidArgument(
        "--offset: applies to pairing by time, and the KITTI files are paired by index "
        "(--pairing time pairs them by their line-index stamps)");
  }
  if (r.gt_to_camera) {
    if (in.gt.frame == "camera") {
      return Status::InvalidArgument("--gt-to-camera: the ground truth " + r.gt_path.string() +
                                     " already holds camera poses (" + std::string(FormatName(in.gt_format)) +
                                     " format); the option converts body (IMU) poses");
    }
    Result<CameraCalibration> cam = io::ReadEurocCameraYaml(*r.gt_to_camera);
    if (!cam.ok()) return cam.status().WithContext("--gt-to-camera");
    r.options.gt_T_b_c = cam->T_b_c;
  }
  return in;
}

// Once per file, when pairing by time: how far its stamps are from sorted, and that evo's rule still pairs them.
void WarnAboutStampOrder(std::string_view role, const Trajectory& t) {
  const eval::StampDisorder d = eval::CountStampDisorder(t);
  if (!d.any()) return;
  std::fprintf(stderr,
               "attslam eval: warning: %s: %zu repeated stamps, %zu rows out of order; paired as evo does: nearest "
               "row, first on ties\n",
               eval::DescribeTrajectory(role, t).c_str(), d.repeated, d.out_of_order);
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

nlohmann::json ReportJson(const EvalRequest& r, const Inputs& in, const eval::EvalReport& rep) {
  const Trajectory& gt = in.gt;
  const Trajectory& est = in.est;
  const Sim3d& S = rep.alignment.S_gt_est;
  const Eigen::Quaterniond& q = S.unit_quaternion();
  const Eigen::Vector3d& t = S.translation();
  nlohmann::json j;
  j["gt"] = r.gt_path.string();
  j["est"] = r.est_path.string();
  j["format"] = FormatName(r.format);  // as requested: auto, or the explicit choice
  j["gt_format"] = FormatName(in.gt_format);
  j["est_format"] = FormatName(in.est_format);
  j["gt_poses"] = gt.size();
  j["est_poses"] = est.size();
  j["gt_frame"] = rep.gt_converted_to_camera ? "camera" : gt.frame;
  if (r.gt_to_camera) j["gt_to_camera"] = r.gt_to_camera->string();
  j["pairing"] = eval::PairingName(r.options.pairing);
  if (r.options.pairing == eval::Pairing::kByTime) {
    j["max_dt_s"] = r.options.max_dt_s;
    j["offset_s"] = r.options.offset_s;
    j["pairs_follow"] = rep.association.follows_gt_rows ? "gt" : "est";  // whose rows, in file order, were paired
  }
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
  if (rep.scale_drift) {
    const eval::ScaleDriftResult& d = *rep.scale_drift;
    nlohmann::json windows = nlohmann::json::array();
    for (const eval::ScaleWindow& w : d.windows) {
      windows.push_back({{"start_s", w.start_s},
                         {"pairs", w.pairs},
                         {"gt_path_m", w.gt_path_m},
                         {"counted", w.counted},
                         {"scale", w.scale},
                         {"rmse_m", w.rmse_m}});
    }
    j["scale_drift"] = {{"window_s", r.options.scale_windows->window_s},
                        {"step_s", r.options.scale_windows->step_s},
                        {"min_path_m", r.options.scale_windows->min_path_m},
                        {"windows_counted", d.counted},
                        {"min_scale", d.min_scale},
                        {"max_scale", d.max_scale},
                        {"ratio", d.ratio ? nlohmann::json(*d.ratio) : nlohmann::json()},
                        {"windows", windows}};
  }
  return j;
}

void PrintStatsRow(const char* label, const eval::ErrorStats& s) {
  std::printf("%-15s %11.6f %11.6f %11.6f %11.6f %11.6f %11.6f %7zu\n", label, s.rmse, s.mean, s.median, s.std, s.min,
              s.max, s.count);
}

void PrintHuman(const EvalRequest& r, const Inputs& in, const eval::EvalReport& rep) {
  std::printf("ground truth : %s (%s, %zu poses, %s)\n", r.gt_path.string().c_str(),
              std::string(FormatName(in.gt_format)).c_str(), in.gt.size(),
              rep.gt_converted_to_camera ? "body -> camera with T_BS" : in.gt.frame.c_str());
  std::printf("estimate     : %s (%s, %zu poses)\n", r.est_path.string().c_str(),
              std::string(FormatName(in.est_format)).c_str(), in.est.size());
  if (r.options.pairing == eval::Pairing::kByTime) {
    std::printf("pairs        : %zu by time (max_dt %g s, offset %g s, largest |dt| %.6f s)\n", rep.association.size(),
                r.options.max_dt_s, r.options.offset_s, rep.association.max_abs_dt_s);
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
  if (!rep.scale_drift) return;
  const eval::ScaleDriftResult& d = *rep.scale_drift;
  std::printf("\nscale per %g s window (sliding by %g s; counted with >= %g m of ground-truth path):\n",
              r.options.scale_windows->window_s, r.options.scale_windows->step_s,
              r.options.scale_windows->min_path_m);
  std::printf("%9s %7s %11s %11s %11s\n", "start [s]", "pairs", "path [m]", "scale", "rmse [m]");
  for (const eval::ScaleWindow& w : d.windows) {
    if (w.counted) {
      std::printf("%9.1f %7zu %11.3f %11.5f %11.6f\n", w.start_s, w.pairs, w.gt_path_m, w.scale, w.rmse_m);
    } else {
      std::printf("%9.1f %7zu %11.3f %11s %11s\n", w.start_s, w.pairs, w.gt_path_m, "-", "-");
    }
  }
  if (d.ratio) {
    std::printf("scale drift  : max / min = %.4f (%zu windows counted; min at %.1f s, max at %.1f s)\n", *d.ratio,
                d.counted, d.windows[d.worst_low].start_s, d.windows[d.worst_high].start_s);
  } else {
    std::printf("scale drift  : no window with enough ground-truth path\n");
  }
}

}  // namespace

CommandText EvalCommandText() {
  CommandText t;
  t.name = "eval";
  t.summary = "evaluate a trajectory against ground truth: ATE, RPE, SE(3) log RMSE";
  t.usage = "attslam eval --gt FILE --est FILE [options]";
  t.description =
      "Pairs the estimate's poses with the ground truth's (by time as evo's associate_trajectories: each row of\n"
      "the trajectory with fewer poses, in file order, takes the other's row of nearest stamp, the first on ties,\n"
      "within --max-dt (alias --max-diff), after adding --offset to the estimate's stamps; or by line index, the\n"
      "default for KITTI), aligns the estimate's positions onto the ground truth (Umeyama: se3 = rotation +\n"
      "translation, sim3 = with scale, for monocular runs) and reports the absolute trajectory error (ATE,\n"
      "translation after alignment), the relative pose error over --delta frames or metres of ground-truth path\n"
      "(RPE, translation and rotation), and the RMSE of the SE(3) log error without alignment. Repeated and\n"
      "unsorted stamps are read as written, with a warning per file.\n"
      "Formats: auto (the default: a folder is a EuRoC sequence; a file whose first line is a '#timestamp ...\n"
      "p_RS_R_x ...' header is EuRoC csv, ground truth or estimate; rows of 8 numbers are TUM, of 12 KITTI),\n"
      "tum (both files TUM), kitti (both KITTI 3x4 pose files), euroc (ground truth an EuRoC\n"
      "state_groundtruth_estimate0/data.csv or its sequence folder, estimate TUM). --gt-to-camera moves a\n"
      "body-frame ground truth to the camera with the T_BS of a EuRoC sensor.yaml: T_w_c = T_w_b * T_b_c.\n"
      "--scale-windows S fits a Sim(3) per S-second window of the estimate and reports max/min of the scales,\n"
      "counting windows with --scale-min-path metres of ground-truth path: a monocular map whose scale jumps\n"
      "(after a stand-still, a re-initialisation) shows it here even when its global ATE looks fair.";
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
  Result<Inputs> inputs = LoadInputs(*req);
  if (!inputs.ok()) {
    PrintError("eval", inputs.status());
    return kExitFailure;
  }
  if (req->options.pairing == eval::Pairing::kByTime) {
    WarnAboutStampOrder("ground truth", inputs->gt);
    WarnAboutStampOrder("estimate", inputs->est);
  }
  Result<eval::EvalReport> report = eval::Evaluate(inputs->gt, inputs->est, req->options);
  if (!report.ok()) {
    PrintError("eval", report.status());
    return kExitFailure;
  }
  if (req->json) {
    std::printf("%s\n", ReportJson(*req, *inputs, *report).dump(2).c_str());
  } else {
    PrintHuman(*req, *inputs, *report);
  }
  return kExitOk;
}

}  // namespace attslam::cli
