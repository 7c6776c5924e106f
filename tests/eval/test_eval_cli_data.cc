// `attslam eval` on the reference trajectories of ../shared/data/trajectories (see test_reference_data.cc).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/eval/cli_test_util.h"
#include "tests/support/test_data.h"

namespace attslam::eval {
namespace {

using testing::RunEvalInProcess;

nlohmann::json RunJson(std::vector<std::string> argv) {
  argv.push_back("--json");
  const auto r = RunEvalInProcess(argv);
  EXPECT_EQ(r.code, cli::kExitOk) << r.err;
  return r.code == cli::kExitOk ? nlohmann::json::parse(r.out) : nlohmann::json{};
}

TEST(EvalCliData, KittiAteSe3AndSim3) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt, "trajectories/KITTI_00_gt.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est, "trajectories/KITTI_00_ORB.txt");
  const nlohmann::json se3 =
      RunJson({"--gt", gt.string(), "--est", est.string(), "--format", "kitti", "--align", "se3"});
  ASSERT_FALSE(se3.empty());
  EXPECT_EQ(se3["pairing"], "index");
  EXPECT_EQ(se3["pairs"], 4541);
  EXPECT_NEAR(se3["ate_m"]["rmse"].get<double>(), 1.3034497145650266, 1e-9);
  EXPECT_NEAR(se3["ate_m"]["mean"].get<double>(), 1.1569971285389768, 1e-9);
  EXPECT_NEAR(se3["ate_m"]["median"].get<double>(), 1.065624769555848, 1e-9);
  EXPECT_NEAR(se3["ate_m"]["max"].get<double>(), 3.587949120678954, 1e-9);
  EXPECT_NEAR(se3["ate_m"]["min"].get<double>(), 0.06931322021483087, 1e-9);
  EXPECT_EQ(se3["alignment"]["scale"].get<double>(), 1.0);

  const nlohmann::json sim3 = RunJson({"--gt", gt.string(), "--est", est.string(), "--format", "kitti"});
  ASSERT_FALSE(sim3.empty());
  EXPECT_EQ(sim3["alignment"]["type"], "sim3");
  EXPECT_NEAR(sim3["ate_m"]["rmse"].get<double>(), 0.9377091, 1e-6);
  EXPECT_NEAR(sim3["alignment"]["scale"].get<double>(), 1.0046981, 1e-6);
}

TEST(EvalCliData, KittiRpe10Metres) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt, "trajectories/KITTI_00_gt.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est, "trajectories/KITTI_00_ORB.txt");
  const nlohmann::json j = RunJson({"--gt", gt.string(), "--est", est.string(), "--format", "kitti", "--align", "se3",
                                    "--delta", "10", "--delta-unit", "m"});
  ASSERT_FALSE(j.empty());
  EXPECT_EQ(j["rpe"]["pairs"], 356);
  EXPECT_NEAR(j["rpe"]["translation_m"]["rmse"].get<double>(), 0.2181414, 2e-6);
}

TEST(EvalCliData, Slambook2LogRmse) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt, "trajectories/slambook2_ch4/groundtruth.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est, "trajectories/slambook2_ch4/estimated.txt");
  const nlohmann::json by_index = RunJson({"--gt", gt.string(), "--est", est.string(), "--pairing", "index"});
  ASSERT_FALSE(by_index.empty());
  EXPECT_EQ(by_index["se3_log"]["count"], 612);
  EXPECT_NEAR(by_index["se3_log"]["rmse"].get<double>(), 2.2072786, 1e-6);
  // By time the default 10 ms window leaves 2 poses out; 20 ms pairs them all.
  EXPECT_EQ(RunJson({"--gt", gt.string(), "--est", est.string()})["pairs"], 610);
  const nlohmann::json wide = RunJson({"--gt", gt.string(), "--est", est.string(), "--max-dt", "0.02"});
  EXPECT_EQ(wide["pairs"], 612);
  EXPECT_NEAR(wide["se3_log"]["rmse"].get<double>(), 2.2072786, 1e-6);
}

TEST(EvalCliData, EurocGroundTruthFolderToCamera) {
  ATTSLAM_REQUIRE_SHARED_DATA(seq, "euroc/V1_01_micro");
  ATTSLAM_REQUIRE_SHARED_DATA(est, "euroc_gt/V1_01_easy.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(yaml, "euroc_gt/cam0_sensor.yaml");
  // The folder's ground truth (body) against the same ground truth as TUM (body): identical without the
  // extrinsic; moved to the camera, the lever arm of T_BS shows.
  const nlohmann::json same =
      RunJson({"--gt", seq.string(), "--est", est.string(), "--format", "euroc", "--align", "none"});
  ASSERT_FALSE(same.empty());
  EXPECT_EQ(same["pairs"], 115);
  EXPECT_EQ(same["gt_frame"], "body");
  EXPECT_LT(same["ate_m"]["max"].get<double>(), 2e-6);
  const nlohmann::json cam = RunJson({"--gt", seq.string(), "--est", est.string(), "--format", "euroc", "--align",
                                      "none", "--gt-to-camera", yaml.string()});
  ASSERT_FALSE(cam.empty());
  EXPECT_EQ(cam["gt_frame"], "camera");
  // |t_BS| = 0.0689 m: the camera centre is that far from the body origin at every pose.
  EXPECT_NEAR(cam["ate_m"]["mean"].get<double>(), 0.0689, 2e-4);
  EXPECT_LT(cam["ate_m"]["std"].get<double>(), 1e-5);
}

TEST(EvalCliData, KittiWithExtrinsicIsRejected) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt, "trajectories/KITTI_00_gt.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(yaml, "euroc_gt/cam0_sensor.yaml");
  const auto r = RunEvalInProcess(
      {"--gt", gt.string(), "--est", gt.string(), "--format", "kitti", "--gt-to-camera", yaml.string()});
  EXPECT_EQ(r.code, cli::kExitFailure);
  EXPECT_NE(r.err.find("already holds camera poses"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace attslam::eval
