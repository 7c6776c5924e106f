#include "runtime/io/kitti.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/io/io_test_util.h"
#include "tests/support/test_data.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::TempDir;
using testing::WriteText;

TEST(KittiPoses, ReadsKitti00WithTimes) {
  ATTSLAM_REQUIRE_SHARED_DATA(dir, "trajectories");
  const Result<Trajectory> gt = ReadKittiPoses(dir / "KITTI_00_gt.txt", dir / "KITTI_00_gt_times.txt");
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  ASSERT_EQ(gt->size(), 4541u);
  EXPECT_EQ(gt->frame, "camera");
  EXPECT_EQ(gt->poses[0].t_ns, 0);
  EXPECT_EQ(gt->poses[1].t_ns, 103735900LL);  // "1.037359e-01"
  // Line 2: ... -4.690294e-02 ... -2.839928e-02 ... 8.586941e-01 (translation column).
  EXPECT_EQ(gt->poses[1].T_w_x.translation(), Eigen::Vector3d(-4.690294e-02, -2.839928e-02, 8.586941e-01));
  const Eigen::Matrix3d R = gt->poses[1].T_w_x.rotation();
  EXPECT_NEAR(R(0, 0), 9.999978e-01, 1e-6);
  EXPECT_NEAR(R(0, 1), 5.272628e-04, 1e-6);
  EXPECT_NEAR(R(2, 1), 1.155958e-03, 1e-6);

  const Result<Trajectory> est = ReadKittiPoses(dir / "KITTI_00_ORB.txt");
  ASSERT_TRUE(est.ok()) << est.status().ToString();
  ASSERT_EQ(est->size(), 4541u);
  EXPECT_EQ(est->poses[4540].t_ns, 4540 * kKittiIndexStepNs);
}

TEST(KittiPoses, BadInput) {
  TempDir tmp;
  const fs::path path = tmp / "p.txt";
  const std::string identity = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  WriteText(path, identity + "1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_THAT(ReadKittiPoses(path).status().message(),
              HasSubstr(path.string() + ":2: expected 12 numbers (row-major 3x4 [R|t]), found 11"));
  WriteText(path, identity + "1 0 0 0 0 1 0 0 0 0 1 nan\n");
  EXPECT_THAT(ReadKittiPoses(path).status().message(),
              HasSubstr(path.string() + ":2: number 12: expected a finite number, found 'nan'"));
  WriteText(path, "2 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT(ReadKittiPoses(path).status().message(), HasSubstr(":1: the 3x3 block is not a rotation"));
  WriteText(path, "-1 0 0 0 0 1 0 0 0 0 1 0\n");  // a reflection, det -1
  EXPECT_THAT(ReadKittiPoses(path).status().message(), HasSubstr(":1: the 3x3 block is not a rotation"));
  WriteText(path, "");
  EXPECT_EQ(ReadKittiPoses(path).status().message(), path.string() + ": no poses (empty trajectory)");

  const fs::path times = tmp / "times.txt";
  WriteText(path, identity + identity);
  WriteText(times, "0.0\n");
  EXPECT_THAT(ReadKittiPoses(path, times).status().message(),
              HasSubstr(times.string() + ": has 1 times for 2 poses in " + path.string()));
  WriteText(times, "0.5\n0.5\n");
  EXPECT_THAT(ReadKittiPoses(path, times).status().message(),
              HasSubstr(times.string() + ":2: times must increase: 0.500000000 s is not after 0.500000000 s (line 1)"));
  WriteText(times, "0.5\nsoon\n");
  EXPECT_THAT(ReadKittiPoses(path, times).status().message(),
              HasSubstr(":2: expected a time in seconds, found 'soon'"));
}

TEST(KittiPoses, WriterRoundTrip) {
  TempDir tmp;
  Trajectory traj;
  for (int i = 0; i < 4; ++i) {
    const Vector6d xi = (Vector6d() << 1.0 / 3.0 * i, 2.0, -0.1, 0.2 * i, 1.0 / 7.0, -2.5).finished();
    traj.poses.push_back({1317384506000000000LL + 103735900LL * i, SE3d::Exp(xi)});
  }
  const fs::path path = tmp / "p.txt", times = tmp / "t.txt";
  ASSERT_TRUE(WriteKittiPoses(path, traj, times).ok());
  const Result<Trajectory> back = ReadKittiPoses(path, times);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back->poses[i].t_ns, traj.poses[i].t_ns);
    EXPECT_EQ(back->poses[i].T_w_x.translation(), traj.poses[i].T_w_x.translation());
    EXPECT_LT((back->poses[i].T_w_x.matrix() - traj.poses[i].T_w_x.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  }
  // Without a times file the stamps are the line index in seconds.
  const Result<Trajectory> indexed = ReadKittiPoses(path);
  ASSERT_TRUE(indexed.ok());
  EXPECT_EQ(indexed->poses[3].t_ns, 3 * kKittiIndexStepNs);
}

}  // namespace
}  // namespace attslam::io
