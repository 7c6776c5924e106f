// The eval library against the reference values of ../shared/data/trajectories (README.md, expected.json):
// evo's stored APE/RPE results for KITTI 00 / ORB-SLAM and slambook2 ch4's SE(3) log RMSE.
#include <gtest/gtest.h>

#include "runtime/eval/alignment.h"
#include "runtime/eval/association.h"
#include "runtime/eval/evaluate.h"
#include "runtime/eval/metrics.h"
#include "runtime/io/euroc.h"
#include "runtime/io/kitti.h"
#include "runtime/io/tum.h"
#include "tests/support/test_data.h"

namespace attslam::eval {
namespace {

struct KittiPair {
  Trajectory gt, est;
  Association assoc;
};

// KITTI files have no stamps (the times file belongs to the ground truth only): pair by line index.
KittiPair LoadKitti(const std::filesystem::path& gt_path, const std::filesystem::path& est_path) {
  KittiPair k;
  auto gt = io::ReadKittiPoses(gt_path);
  auto est = io::ReadKittiPoses(est_path);
  EXPECT_TRUE(gt.ok()) << gt.status().ToString();
  EXPECT_TRUE(est.ok()) << est.status().ToString();
  if (!gt.ok() || !est.ok()) return k;
  k.gt = *gt;
  k.est = *est;
  auto a = AssociateByIndex(k.gt, k.est);
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  if (a.ok()) k.assoc = *a;
  return k;
}

TEST(EvalReferenceData, KittiAteSe3MatchesEvo) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt_path, "trajectories/KITTI_00_gt.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est_path, "trajectories/KITTI_00_ORB.txt");
  const KittiPair k = LoadKitti(gt_path, est_path);
  ASSERT_EQ(k.assoc.size(), 4541u);
  auto al = AlignTrajectories(k.gt, k.est, k.assoc, Alignment::kSe3);
  ASSERT_TRUE(al.ok()) << al.status().ToString();
  const ErrorStats s = ComputeAte(k.gt, k.est, k.assoc, al->S_gt_est).translation;
  // evo's stored stats.json (orb_ape.zip), full precision; this implementation agrees to ~1e-13.
  EXPECT_NEAR(s.rmse, 1.3034497145650266, 1e-9);
  EXPECT_NEAR(s.mean, 1.1569971285389768, 1e-9);
  EXPECT_NEAR(s.median, 1.065624769555848, 1e-9);
  EXPECT_NEAR(s.max, 3.587949120678954, 1e-9);
  EXPECT_NEAR(s.min, 0.06931322021483087, 1e-9);
  EXPECT_NEAR(s.std, 0.6002822693968323, 1e-9);
  EXPECT_NEAR(s.sse, 7715.073440292808, 1e-6);
  EXPECT_EQ(s.count, 4541u);
  EXPECT_DOUBLE_EQ(al->scale, 1.0);
}

TEST(EvalReferenceData, KittiTimesFileBelongsToTheGroundTruthOnly) {
  // KITTI_00_gt_times.txt has one stamp per ground-truth pose (0 to 470.58 s, ~10 Hz); the ORB estimate has no
  // times file, so the reader stamps it i seconds. Pairing by time would pair the wrong poses: pair by index.
  ATTSLAM_REQUIRE_SHARED_DATA(gt_path, "trajectories/KITTI_00_gt.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(times_path, "trajectories/KITTI_00_gt_times.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est_path, "trajectories/KITTI_00_ORB.txt");
  auto gt = io::ReadKittiPoses(gt_path, times_path);
  auto est = io::ReadKittiPoses(est_path);
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  ASSERT_TRUE(est.ok()) << est.status().ToString();
  ASSERT_EQ(gt->size(), 4541u);
  EXPECT_EQ(gt->poses.back().t_ns, 470'581'600'000);
  auto by_index = AssociateByIndex(*gt, *est);
  ASSERT_TRUE(by_index.ok());
  auto al = AlignTrajectories(*gt, *est, *by_index, Alignment::kSe3);
  ASSERT_TRUE(al.ok());
  EXPECT_NEAR(ComputeAte(*gt, *est, *by_index, al->S_gt_est).translation.rmse, 1.3034497145650266, 1e-9);
  auto by_time = AssociateByTime(*gt, *est);
  ASSERT_TRUE(by_time.ok());
  EXPECT_LT(by_time->size(), 500u);  // only where i s happens to fall within 10 ms of a ground-truth stamp
}

TEST(EvalReferenceData, KittiAteSim3) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt_path, "trajectories/KITTI_00_gt.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est_path, "trajectories/KITTI_00_ORB.txt");
  const KittiPair k = LoadKitti(gt_path, est_path);
  ASSERT_EQ(k.assoc.size(), 4541u);
  auto al = AlignTrajectories(k.gt, k.est, k.assoc, Alignment::kSim3);
  ASSERT_TRUE(al.ok()) << al.status().ToString();
  const ErrorStats s = ComputeAte(k.gt, k.est, k.assoc, al->S_gt_est).translation;
  // expected.json, 7 decimals.
  EXPECT_NEAR(s.rmse, 0.9377091, 1e-6);
  EXPECT_NEAR(s.mean, 0.8726926, 1e-6);
  EXPECT_NEAR(s.median, 0.844691, 1e-6);
  EXPECT_NEAR(s.max, 2.6934999, 1e-6);
  EXPECT_NEAR(s.min, 0.1795147, 1e-6);
  EXPECT_NEAR(al->scale, 1.0046981, 1e-6);
}

TEST(EvalReferenceData, KittiRpe10MetresAlongGroundTruthPath) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt_path, "trajectories/KITTI_00_gt.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est_path, "trajectories/KITTI_00_ORB.txt");
  const KittiPair k = LoadKitti(gt_path, est_path);
  ASSERT_EQ(k.assoc.size(), 4541u);
  RpeOptions o;
  o.delta = 10;
  o.unit = DeltaUnit::kMetres;
  o.path_from = PathFrom::kGroundTruth;
  auto r = ComputeRpe(k.gt, k.est, k.assoc, Sim3d(), o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->translation.count, 356u);
  // expected.json (an independent numpy implementation on the raw 3x4 matrices). The file's rotations carry 7
  // digits and are not orthonormal to 1e-7; SE3d re-orthonormalises them, which moves relative translations
  // over 10 m by up to ~1e-6 m, hence the tolerance (the estimate-path test below matches evo to 1e-8).
  EXPECT_NEAR(r->translation.rmse, 0.2181414, 2e-6);
  EXPECT_NEAR(r->translation.mean, 0.1669978, 2e-6);
  EXPECT_NEAR(r->translation.median, 0.1384571, 2e-6);
  EXPECT_NEAR(r->translation.max, 1.3811814, 2e-6);
  EXPECT_NEAR(r->translation.min, 0.0247525, 2e-6);
  EXPECT_NEAR(r->translation.std, 0.1403474, 2e-6);
  // An se3 alignment leaves relative errors unchanged.
  auto al = AlignTrajectories(k.gt, k.est, k.assoc, Alignment::kSe3);
  ASSERT_TRUE(al.ok());
  auto r_aligned = ComputeRpe(k.gt, k.est, k.assoc, al->S_gt_est, o);
  ASSERT_TRUE(r_aligned.ok());
  EXPECT_NEAR(r_aligned->translation.rmse, r->translation.rmse, 1e-9);
  EXPECT_NEAR(r_aligned->rotation.rmse, r->rotation.rmse, 1e-9);
}

TEST(EvalReferenceData, KittiRpe10MetresAlongEstimatePathMatchesStoredEvo) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt_path, "trajectories/KITTI_00_gt.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est_path, "trajectories/KITTI_00_ORB.txt");
  const KittiPair k = LoadKitti(gt_path, est_path);
  ASSERT_EQ(k.assoc.size(), 4541u);
  RpeOptions o;
  o.delta = 10;
  o.unit = DeltaUnit::kMetres;
  o.path_from = PathFrom::kEstimate;
  auto r = ComputeRpe(k.gt, k.est, k.assoc, Sim3d(), o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->translation.count, 353u);
  EXPECT_NEAR(r->translation.rmse, 0.22626134329310163, 1e-7);  // evo's stored orb_rpe stats.json
  EXPECT_NEAR(r->translation.mean, 0.1690175, 1e-6);
  EXPECT_NEAR(r->translation.median, 0.1384849, 1e-6);
  EXPECT_NEAR(r->translation.max, 1.2722093, 1e-6);
}

TEST(EvalReferenceData, Slambook2Se3LogRmse) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt_path, "trajectories/slambook2_ch4/groundtruth.txt");
  ATTSLAM_REQUIRE_SHARED_DATA(est_path, "trajectories/slambook2_ch4/estimated.txt");
  auto gt_read = io::ReadTumTrajectory(gt_path);
  auto est_read = io::ReadTumTrajectory(est_path);
  ASSERT_TRUE(gt_read.ok()) << gt_read.status().ToString();
  ASSERT_TRUE(est_read.ok()) << est_read.status().ToString();
  const Trajectory& gt = *gt_read;
  const Trajectory& est = *est_read;
  // The two files are paired line by line (their stamps differ by up to 18 ms).
  auto assoc = AssociateByIndex(gt, est);
  ASSERT_TRUE(assoc.ok()) << assoc.status().ToString();
  const LogErrorResult r = ComputeSe3LogRmse(gt, est, *assoc);
  EXPECT_EQ(r.count, 612u);
  EXPECT_NEAR(r.rmse, 2.2072786, 1e-6);
  EXPECT_NEAR(r.rms_translation, 0.0280584, 1e-6);
  EXPECT_NEAR(r.rms_rotation, 2.2071002, 1e-6);
  // Translation-only RMSE without alignment.
  EXPECT_NEAR(ComputeAte(gt, est, *assoc, Sim3d()).translation.rmse, 0.0231005, 1e-6);

  // Pairing by time needs max_dt >= 17.5 ms here and then gives the same 612 pairs; the default 10 ms drops 2.
  auto by_time = AssociateByTime(gt, est, 0.02);
  ASSERT_TRUE(by_time.ok()) << by_time.status().ToString();
  ASSERT_EQ(by_time->size(), 612u);
  for (const PosePair& p : by_time->pairs) ASSERT_EQ(p.gt, p.est);
  EXPECT_NEAR(by_time->max_abs_dt_s, 0.0175, 1e-4);
  auto narrow = AssociateByTime(gt, est);
  ASSERT_TRUE(narrow.ok());
  EXPECT_EQ(narrow->size(), 610u);
}

TEST(EvalReferenceData, EurocCsvAgainstTheSameGroundTruthAsTum) {
  // The micro sequence's state_groundtruth csv holds rows of open_vins' V1_01_easy ground truth (ns stamps, full
  // digits); euroc_gt/V1_01_easy.txt is the same trajectory as TUM (stamps to 10 us, positions to 1 um). Paired
  // by time every csv row finds its TUM row, and the positions agree to their rounding.
  ATTSLAM_REQUIRE_SHARED_DATA(csv, "euroc/V1_01_micro/mav0/state_groundtruth_estimate0/data.csv");
  ATTSLAM_REQUIRE_SHARED_DATA(tum, "euroc_gt/V1_01_easy.txt");
  auto gt = io::ReadEurocGroundTruth(csv);
  auto est = io::ReadTumTrajectory(tum);
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  ASSERT_TRUE(est.ok()) << est.status().ToString();
  EvalOptions o;
  o.alignment = Alignment::kNone;
  auto r = Evaluate(*gt, *est, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->association.size(), gt->size());
  EXPECT_LT(r->association.max_abs_dt_s, 1e-5);
  EXPECT_LT(r->ate.translation.max, 2e-6);
  EXPECT_LT(r->rpe.rotation.max, 1e-5);
}

}  // namespace
}  // namespace attslam::eval
