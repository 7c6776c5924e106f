// `attslam eval` on small trajectories written to a temporary folder: options, exit codes, output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "runtime/eval/metrics.h"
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
      {{"--gt", gt, "--est", est, "--format", "csv"}, "--format: expected tum, kitti or euroc"},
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
