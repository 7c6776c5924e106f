// `attslam eval` on small trajectories written to a temporary folder: options, exit codes, output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "runtime/eval/metrics.h"
#include "runtime/io/kitti.h"
#include "runtime/io/text_file.h"
#include "runtime/io/tum.h"
#include "tests/eval/cli_test_util.h"
#include "tests/eval/eval_test_util.h"

namespace attslam::eval {
namespace {

namespace fs = std::filesystem;
using testing::RunEvalInProcess;

// EuRoC's cam0 T_BS (euroc_gt/cam0_sensor.yaml), as a sensor.yaml of our own so the test needs no shared data.
constexpr const char* kSensorYaml = R"(%YAML:1.0
sensor_type: camera
comment: VI-Sensor cam0 (MT9M034)
T_BS:
  cols: 4
  rows: 4
  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
         0.0, 0.0, 0.0, 1.0]
rate_hz: 20
resolution: [752, 480]
camera_model: pinhole
intrinsics: [458.654, 457.296, 367.215, 248.375]
distortion_model: radial-tangential
distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
)";

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("attslam_eval_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    // Body ground truth at 200 Hz; a monocular camera estimate at 20 Hz in its own frame and scale.
    gt_ = testing::Helix(600, 5'000'000);
    Trajectory sub;
    for (std::size_t k = 0; k < gt_.size(); k += 10) sub.poses.push_back(gt_.poses[k]);
    T_b_c_ = SE3d::FromMatrix3x4((Matrix34d() << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
                                  0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768, -0.0257744366974,
                                  0.00375618835797, 0.999660727178, 0.00981073058949)
                                     .finished());
    cam_est_ = testing::Transformed(BodyToCamera(sub, T_b_c_), testing::ExampleSim3().inverse());
    ASSERT_TRUE(io::WriteTumTrajectory(Path("gt.txt"), gt_).ok());
    ASSERT_TRUE(io::WriteTumTrajectory(Path("est.txt"), cam_est_).ok());
    std::ofstream(Path("sensor.yaml")) << kSensorYaml;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    fs::create_directories((dir_ / name).parent_path());
    std::ofstream(dir_ / name) << text;
    return Path(name);
  }

  fs::path dir_;
  Trajectory gt_, cam_est_;
  SE3d T_b_c_;
};

TEST_F(EvalCli, JsonReportOfAMonocularRunWithTheExtrinsic) {
  const auto r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("est.txt"), "--gt-to-camera",
                                   Path("sensor.yaml"), "--align", "sim3", "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pairs"], 60);
  EXPECT_EQ(j["gt_poses"], 600);
  EXPECT_EQ(j["est_poses"], 60);
  EXPECT_EQ(j["gt_frame"], "camera");
  EXPECT_EQ(j["pairing"], "time");
  EXPECT_EQ(j["alignment"]["type"], "sim3");
  // TUM files keep every digit (shortest exact form), so the errors vanish up to rounding.
  EXPECT_NEAR(j["alignment"]["scale"].get<double>(), 2.5, 1e-9);
  EXPECT_LT(j["ate_m"]["max"].get<double>(), 1e-8);
  EXPECT_EQ(j["ate_m"]["count"], 60);
  EXPECT_LT(j["rpe"]["translation_m"]["max"].get<double>(), 1e-8);
  EXPECT_LT(j["rpe"]["rotation_deg"]["max"].get<double>(), 1e-6);
  EXPECT_EQ(j["rpe"]["pairs"], 59);
  EXPECT_EQ(j["se3_log"]["count"], 60);
}

TEST_F(EvalCli, WithoutTheExtrinsicTheBodyCameraRotationShowsInRpe) {
  const auto r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("est.txt"), "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["alignment"]["type"], "sim3");  // the default
  EXPECT_EQ(j["gt_frame"], "unknown");        // a TUM file does not say which frame it holds
  EXPECT_GT(j["rpe"]["rotation_deg"]["rmse"].get<double>(), 1.0);
}

TEST_F(EvalCli, HumanTable) {
  const auto r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("est.txt"), "--gt-to-camera",
                                   Path("sensor.yaml"), "--delta", "2", "--delta-unit", "m"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  EXPECT_NE(r.out.find("pairs        : 60 by time"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("alignment    : sim3, scale 2.5000000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ATE [m]"), std::string::npos);
  EXPECT_NE(r.out.find("RPE [m]/2m"), std::string::npos);
  EXPECT_NE(r.out.find("RPE [deg]"), std::string::npos);
  EXPECT_NE(r.out.find("SE(3) log RMSE (no alignment)"), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(EvalCli, ScaleWindowsReportTheDriftOfAMonocularEstimate) {
  // The helix is 3 s long (600 poses at 200 Hz); 1 s windows sliding by 0.5 s, each with ~1.3 m of path. The
  // estimate keeps scale 2.5 throughout: every window fits it and the drift is 1.
  const auto r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("est.txt"), "--gt-to-camera",
                                   Path("sensor.yaml"), "--scale-windows", "1", "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& d = j["scale_drift"];
  EXPECT_EQ(d["window_s"], 1.0);
  EXPECT_EQ(d["step_s"], 0.5);
  EXPECT_EQ(d["min_path_m"], 1.0);
  ASSERT_GE(d["windows_counted"].get<int>(), 4);
  EXPECT_NEAR(d["ratio"].get<double>(), 1.0, 1e-9);
  for (const auto& w : d["windows"]) {
    if (w["counted"].get<bool>()) EXPECT_NEAR(w["scale"].get<double>(), 2.5, 1e-9);
  }
  // Without enough path nothing counts: no ratio (null), and the table says so.
  const auto none = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("est.txt"), "--gt-to-camera",
                                      Path("sensor.yaml"), "--scale-windows", "1", "--scale-min-path", "100"});
  ASSERT_EQ(none.code, cli::kExitOk) << none.err;
  EXPECT_NE(none.out.find("scale drift  : no window with enough ground-truth path"), std::string::npos) << none.out;
  // Scale windows measure a Sim(3) scale: refused with another alignment, and for a negative length.
  const auto se3 = RunEvalInProcess(
      {"--gt", Path("gt.txt"), "--est", Path("est.txt"), "--align", "se3", "--scale-windows", "1"});
  EXPECT_EQ(se3.code, cli::kExitUsage);
  EXPECT_NE(se3.err.find("--scale-windows"), std::string::npos) << se3.err;
  const auto neg = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("est.txt"), "--scale-windows", "-1"});
  EXPECT_EQ(neg.code, cli::kExitUsage);
}

TEST_F(EvalCli, UsageErrorsExitWith2AndNameTheOption) {
  const std::string gt = Path("gt.txt"), est = Path("est.txt");
  struct Case {
    std::vector<std::string> argv;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--est", est}, "--gt FILE is required"},
      {{"--gt", gt}, "--est FILE is required"},
      {{"--gt", gt, "--est", est, "--align", "affine"}, "--align: expected none, se3 or sim3"},
      {{"--gt", gt, "--est", est, "--format", "csv"}, "--format: expected auto, tum, kitti or euroc"},
      {{"--gt", gt, "--est", est, "--offset", "soon"}, "--offset: expected a number"},
      {{"--gt", gt, "--est", est, "--offset", "1", "--pairing", "index"}, "--offset: applies to pairing by time"},
      {{"--gt", gt, "--est", est, "--max-diff", "x"}, "expected a number, got 'x'"},
      {{"--gt", gt, "--est", est, "--max-diff", "-1"}, "--max-dt: must be a finite number >= 0 s, got -1"},
      {{"--gt", gt, "--est", est, "--pairing", "nearest"}, "--pairing: expected time or index"},
      {{"--gt", gt, "--est", est, "--max-dt", "abc"}, "--max-dt: expected a number"},
      {{"--gt", gt, "--est", est, "--max-dt", "-1"}, "--max-dt: must be a finite number >= 0 s, got -1"},
      {{"--gt", gt, "--est", est, "--delta", "1.5"}, "--delta: must be a whole number of frames >= 1"},
      {{"--gt", gt, "--est", est, "--delta", "0", "--delta-unit", "m"}, "--delta: must be a length > 0 m"},
      {{"--gt", gt, "--est", est, "--delta-unit", "deg"}, "--delta-unit: expected frames or m"},
  };
  for (const Case& c : cases) {
    const auto r = RunEvalInProcess(c.argv);
    EXPECT_EQ(r.code, cli::kExitUsage) << c.message;
    EXPECT_NE(r.err.find("attslam eval: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << "expected '" << c.message << "' in: " << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST_F(EvalCli, InputErrorsExitWith1AndNameTheFile) {
  // A missing file.
  auto r = RunEvalInProcess({"--gt", Path("missing.txt"), "--est", Path("est.txt")});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("reading the ground truth"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing.txt"), std::string::npos) << r.err;

  // No overlap in time: both ranges in the message.
  Trajectory late = cam_est_;
  for (StampedPose& p : late.poses) p.t_ns += 3'600'000'000'000;
  ASSERT_TRUE(io::WriteTumTrajectory(Path("late.txt"), late).ok());
  r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("late.txt")});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("no overlap in time"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("late.txt) spans [3601."), std::string::npos) << r.err;

  // Two poses only: too few for an alignment, enough without one.
  Trajectory two;
  two.poses = {cam_est_.poses[0], cam_est_.poses[1]};
  ASSERT_TRUE(io::WriteTumTrajectory(Path("two.txt"), two).ok());
  r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("two.txt"), "--align", "se3"});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("at least 3 associated pose pairs, found 2"), std::string::npos) << r.err;
  r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("two.txt"), "--align", "none"});
  EXPECT_EQ(r.code, cli::kExitOk) << r.err;

  // A sensor.yaml that is not there.
  r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Path("est.txt"), "--gt-to-camera", Path("nope.yaml")});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("--gt-to-camera"), std::string::npos) << r.err;
}

// EuRoC csv text of `t`: the ground truth's 17 columns (velocity and biases 0) or an estimate's 8, w first.
std::string EurocCsv(const Trajectory& t, bool ground_truth) {
  std::string out = ground_truth ? "#timestamp,p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],"
                                   "q_RS_z [],v_RS_R_x [m s^-1],v_RS_R_y [m s^-1],v_RS_R_z [m s^-1],b_w_RS_S_x "
                                   "[rad s^-1],b_w_RS_S_y [rad s^-1],b_w_RS_S_z [rad s^-1],b_a_RS_S_x [m s^-2],"
                                   "b_a_RS_S_y [m s^-2],b_a_RS_S_z [m s^-2]\n"
                                 : "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
                                   "q_RS_y [], q_RS_z []\n";
  for (const StampedPose& p : t.poses) {
    const Eigen::Vector3d& x = p.T_w_x.translation();
    const Eigen::Quaterniond& q = p.T_w_x.unit_quaternion();
    out += std::to_string(p.t_ns);
    for (double v : {x.x(), x.y(), x.z(), q.w(), q.x(), q.y(), q.z()}) out += ", " + io::FormatDouble(v);
    out += ground_truth ? ",0,0,0,0,0,0,0,0,0\n" : "\n";
  }
  return out;
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST_F(EvalCli, RepeatedStampsAfterAResetPairAsEvoWithAteByHand) {
  // The ground truth has 3 rows; the estimate (5 rows) repeats 1.10 s (an ORB-SLAM reset) and goes back to
  // 1.05 s. The estimate is longer, so each ground-truth row takes the estimate row of nearest stamp:
  //   gt 1.00 (0,0,0) -> est 1.000 (0,0,0.3)                        error 0.3
  //   gt 1.10 (1,0,0) -> est 1.100 (1,0,0.4), the first of two rows  error 0.4
  //   gt 1.20 (2,0,0) -> est 1.205 (2,1.2,0), |dt| 5 ms = max-diff   error 1.2
  // ATE RMSE (no alignment) = sqrt((0.3^2 + 0.4^2 + 1.2^2) / 3) = sqrt(1.69 / 3) = 0.750555350...
  const std::string gt = Write("gt_a.txt",
                               "1.00 0 0 0 0 0 0 1\n"
                               "1.10 1 0 0 0 0 0 1\n"
                               "1.20 2 0 0 0 0 0 1\n");
  const std::string est = Write("est_a.txt",
                                "1.000 0 0 0.3 0 0 0 1\n"
                                "1.100 1 0 0.4 0 0 0 1\n"
                                "1.100 1 0 1.2 0 0 0 1\n"
                                "1.205 2 1.2 0 0 0 0 1\n"
                                "1.050 7 7 7 0 0 0 1\n");
  auto r = RunEvalInProcess({"--gt", gt, "--est", est, "--align", "none", "--max-diff", "0.005", "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["gt_format"], "tum");
  EXPECT_EQ(j["est_format"], "tum");
  EXPECT_EQ(j["pairs"], 3);
  EXPECT_EQ(j["pairs_follow"], "gt");
  EXPECT_EQ(j["offset_s"], 0.0);
  EXPECT_NEAR(j["max_abs_dt_s"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(j["ate_m"]["rmse"].get<double>(), std::sqrt(1.69 / 3), 1e-9);
  EXPECT_NEAR(j["ate_m"]["rmse"].get<double>(), 0.7505553, 1e-6);
  // One warning, for the estimate only (the ground truth is sorted).
  EXPECT_EQ(Count(r.err, "warning:"), 1u) << r.err;
  EXPECT_NE(r.err.find("attslam eval: warning: estimate (" + est +
                       "): 1 repeated stamps, 1 rows out of order; paired as evo does: nearest row, first on ties"),
            std::string::npos)
      << r.err;

  // 1 ns inside the boundary drops the third pair: sqrt((0.09 + 0.16) / 2) = sqrt(0.125) = 0.353553391...
  r = RunEvalInProcess({"--gt", gt, "--est", est, "--align", "none", "--max-dt", "0.004999999", "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pairs"], 2);
  EXPECT_NEAR(j["ate_m"]["rmse"].get<double>(), 0.3535534, 1e-6);
}

TEST_F(EvalCli, UnsortedGroundTruthAndAnOffsetPairAsEvoWithAteByHand) {
  // Ground truth (6 rows): 2.00 (0,0,0), 2.20 (2,0,0), 2.10 (1,0,0), 2.20 (5,5,5), 2.30 (3,0,0), 2.05 (0.5,0,0):
  // unsorted, 2.20 twice. The estimate (3 rows) runs 0.5 s behind; --offset 0.5 adds that. The ground truth is
  // longer, so each estimate row, in file order, takes the ground-truth row of nearest stamp:
  //   est 1.600 + 0.5 = 2.100 (1,0.6,0)  -> gt 2.10 (1,0,0)                          error 0.6
  //   est 1.700 + 0.5 = 2.200 (2,0,0.8)  -> gt 2.20 (2,0,0), row 2 before row 4       error 0.8
  //   est 1.575 + 0.5 = 2.075 (1.5,0,0)  -> gt 2.10 and 2.05 both 25 ms: row 3 first  error 0.5
  // ATE RMSE = sqrt((0.36 + 0.64 + 0.25) / 3) = sqrt(1.25 / 3) = 0.645497224...
  const std::string gt = Write("gt_b.txt",
                               "# timestamp tx ty tz qx qy qz qw\n"
                               "2.00 0 0 0 0 0 0 1\n"
                               "2.20 2 0 0 0 0 0 1\n"
                               "2.10 1 0 0 0 0 0 1\n"
                               "2.20 5 5 5 0 0 0 1\n"
                               "2.30 3 0 0 0 0 0 1\n"
                               "2.05 0.5 0 0 0 0 0 1\n");
  const std::string est = Write("est_b.txt",
                                "1.600 1 0.6 0 0 0 0 1\n"
                                "1.700 2 0 0.8 0 0 0 1\n"
                                "1.575 1.5 0 0 0 0 0 1\n");
  const std::vector<std::string> common = {"--gt", gt, "--est", est, "--align", "none", "--max-dt", "0.025"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv = common;
    argv.insert(argv.end(), extra.begin(), extra.end());
    return RunEvalInProcess(argv);
  };
  auto r = with({"--offset", "0.5", "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pairs"], 3);
  EXPECT_EQ(j["pairs_follow"], "est");
  EXPECT_EQ(j["offset_s"], 0.5);
  EXPECT_NEAR(j["max_abs_dt_s"].get<double>(), 0.025, 1e-12);
  EXPECT_NEAR(j["ate_m"]["rmse"].get<double>(), std::sqrt(1.25 / 3), 1e-9);
  EXPECT_NEAR(j["ate_m"]["rmse"].get<double>(), 0.6454972, 1e-6);
  EXPECT_EQ(Count(r.err, "warning:"), 2u) << r.err;
  EXPECT_NE(r.err.find("warning: ground truth (" + gt + "): 1 repeated stamps, 2 rows out of order"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("warning: estimate (" + est + "): 0 repeated stamps, 1 rows out of order"), std::string::npos)
      << r.err;

  // The table reports the offset too.
  r = with({"--offset", "0.5"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  EXPECT_NE(r.out.find("pairs        : 3 by time (max_dt 0.025 s, offset 0.5 s, largest |dt| 0.025000 s)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("ground truth : " + gt + " (tum, 6 poses, unknown)"), std::string::npos) << r.out;

  // The same estimate written 0.5 s ahead pairs identically with a negative offset.
  const std::string ahead = Write("est_b_ahead.txt",
                                  "2.600 1 0.6 0 0 0 0 1\n"
                                  "2.700 2 0 0.8 0 0 0 1\n"
                                  "2.575 1.5 0 0 0 0 0 1\n");
  r = RunEvalInProcess(
      {"--gt", gt, "--est", ahead, "--align", "none", "--max-dt", "0.025", "--offset", "-0.5", "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["ate_m"]["rmse"].get<double>(), std::sqrt(1.25 / 3), 1e-9);

  // Without the offset nothing is within 25 ms: a failure naming both files, max_dt and the offset.
  r = with({});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("max_dt = 0.025 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("offset 0 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gt_b.txt"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("est_b.txt"), std::string::npos) << r.err;
}

TEST_F(EvalCli, DetectsEurocCsvGroundTruthFolderAndEstimateCsv) {
  // The fixture's body ground truth as EuRoC's 17-column csv, in a sequence folder too, and the camera estimate
  // as TUM and as an EuRoC-style 8-column csv: all without --format, all with the exact result of the TUM pair.
  const std::string csv = Write("seq/mav0/state_groundtruth_estimate0/data.csv", EurocCsv(gt_, true));
  const std::string est_csv = Write("est.csv", EurocCsv(cam_est_, false));
  struct Case {
    std::string gt, est, gt_format, est_format;
  };
  for (const Case& c : {Case{csv, Path("est.txt"), "euroc", "tum"}, Case{Path("seq"), Path("est.txt"), "euroc", "tum"},
                        Case{csv, est_csv, "euroc", "euroc"}, Case{Path("gt.txt"), est_csv, "tum", "euroc"}}) {
    const auto r = RunEvalInProcess(
        {"--gt", c.gt, "--est", c.est, "--gt-to-camera", Path("sensor.yaml"), "--align", "sim3", "--json"});
    ASSERT_EQ(r.code, cli::kExitOk) << c.gt << " " << c.est << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["format"], "auto");
    EXPECT_EQ(j["gt_format"], c.gt_format) << c.gt;
    EXPECT_EQ(j["est_format"], c.est_format) << c.est;
    EXPECT_EQ(j["pairing"], "time");
    EXPECT_EQ(j["pairs"], 60);
    EXPECT_NEAR(j["alignment"]["scale"].get<double>(), 2.5, 1e-9);
    EXPECT_LT(j["ate_m"]["max"].get<double>(), 1e-8);
    EXPECT_TRUE(r.err.empty()) << r.err;  // sorted files: no warning
  }
  // The explicit choice still reads a EuRoC ground truth with a TUM estimate.
  const auto r = RunEvalInProcess({"--gt", csv, "--est", Path("est.txt"), "--format", "euroc", "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["est_format"], "tum");
}

TEST_F(EvalCli, DetectsKittiAndPairsItByIndex) {
  ASSERT_TRUE(io::WriteKittiPoses(Path("gt_kitti.txt"), gt_).ok());
  ASSERT_TRUE(io::WriteKittiPoses(Path("est_kitti.txt"), testing::Transformed(gt_, testing::ExampleSim3())).ok());
  auto r = RunEvalInProcess({"--gt", Path("gt_kitti.txt"), "--est", Path("est_kitti.txt"), "--json"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["gt_format"], "kitti");
  EXPECT_EQ(j["est_format"], "kitti");
  EXPECT_EQ(j["pairing"], "index");
  EXPECT_EQ(j["pairs"], 600);
  EXPECT_FALSE(j.contains("offset_s"));
  EXPECT_NEAR(j["alignment"]["scale"].get<double>(), 1 / 2.5, 1e-9);
  EXPECT_LT(j["ate_m"]["max"].get<double>(), 1e-8);
  // An offset has no meaning for index pairing.
  r = RunEvalInProcess({"--gt", Path("gt_kitti.txt"), "--est", Path("est_kitti.txt"), "--offset", "1"});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("--offset: applies to pairing by time"), std::string::npos) << r.err;
}

TEST_F(EvalCli, AFileOfNoKnownFormatIsAnErrorNamingTheLine) {
  const std::string seven = Write("seven.txt", "# a comment\n\n1 2 3 4 5 6 7\n");
  auto r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", seven});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("reading the estimate"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(seven + ":3: cannot tell the trajectory format: tried EuRoC csv"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("TUM (8 numbers"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("KITTI (12 numbers"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("found 7 numbers"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());

  const std::string words = Write("words.txt", "\n1 2 3 4 5 6 7 eight\n");
  r = RunEvalInProcess({"--gt", words, "--est", Path("est.txt")});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("reading the ground truth"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(words + ":2: cannot tell the trajectory format"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("field 8 'eight' is not a number"), std::string::npos) << r.err;

  // An empty file, and a folder as the estimate.
  r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", Write("empty.txt", "# nothing\n")});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("empty.txt: no poses"), std::string::npos) << r.err;
  r = RunEvalInProcess({"--gt", Path("gt.txt"), "--est", dir_.string()});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("the estimate must be a trajectory file"), std::string::npos) << r.err;
}

TEST_F(EvalCli, TheBinaryGivesTheSameExitCodes) {
  const std::string bin = ATTSLAM_BINARY;
  ASSERT_TRUE(fs::exists(bin)) << bin;
  auto ok = testing::RunBinary(
      bin, {"eval", "--gt", Path("gt.txt"), "--est", Path("est.txt"), "--gt-to-camera", Path("sensor.yaml"), "--json"});
  ASSERT_EQ(ok.code, 0);
  EXPECT_EQ(nlohmann::json::parse(ok.out)["pairs"], 60);
  EXPECT_EQ(testing::RunBinary(bin, {"eval", "--est", Path("est.txt")}).code, 2);
  EXPECT_EQ(testing::RunBinary(bin, {"eval", "--gt", Path("gt.txt"), "--est", Path("est.txt"), "--bogus"}).code, 2);
  EXPECT_EQ(testing::RunBinary(bin, {"eval", "--gt", Path("none.txt"), "--est", Path("est.txt")}).code, 1);
  EXPECT_EQ(testing::RunBinary(bin, {"eval", "--help"}).code, 0);
}

}  // namespace
}  // namespace attslam::eval
