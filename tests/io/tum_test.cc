#include "runtime/io/tum.h"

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

TEST(TumTrajectory, ReadsWhitespaceCommasAndComments) {
  TempDir tmp;
  const fs::path path = tmp / "t.txt";
  WriteText(path,
            "# timestamp tx ty tz qx qy qz qw\n"
            "1403715273.262142976 1 2 3 0 0 0 1\n"
            "\n"
            "1403715273.3,4,5,6,0,0,1,0  # trailing comment\r\n"
            "  1403715273.4\t7, 8, 9, 1, 0, 0, 0\n");
  const Result<Trajectory> t = ReadTumTrajectory(path, "camera");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->size(), 3u);
  EXPECT_EQ(t->frame, "camera");
  EXPECT_EQ(t->source, path.string());
  EXPECT_EQ(t->poses[0].t_ns, 1403715273262142976LL);
  EXPECT_EQ(t->poses[1].t_ns, 1403715273300000000LL);
  EXPECT_EQ(t->poses[0].T_w_x.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(t->poses[1].T_w_x.unit_quaternion().coeffs(), Eigen::Vector4d(0, 0, 1, 0));  // x y z w
  EXPECT_EQ(t->poses[2].T_w_x.unit_quaternion().coeffs(), Eigen::Vector4d(1, 0, 0, 0));
}

TEST(TumTrajectory, BadInputNamesFileAndLine) {
  TempDir tmp;
  const fs::path path = tmp / "t.txt";
  const auto error = [&](std::string_view text) {
    WriteText(path, text);
    return ReadTumTrajectory(path).status().message();
  };
  EXPECT_THAT(error("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n"),
              HasSubstr(path.string() + ":2: expected 8 fields 'timestamp tx ty tz qx qy qz qw', found 7"));
  EXPECT_THAT(
      error("# c\n2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"),
      HasSubstr(path.string() + ":3: timestamps must increase: 1.000000000 s is not after 2.000000000 s (line 2)"));
  EXPECT_THAT(error("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"), HasSubstr(":2: timestamps must increase"));
  EXPECT_THAT(error("1 0 nan 0 0 0 0 1\n"), HasSubstr(":1: field 3: expected a finite number, found 'nan'"));
  EXPECT_THAT(error("1 0 0 0 0 0 0 inf\n"), HasSubstr(":1: field 8: expected a finite number, found 'inf'"));
  EXPECT_THAT(error("1s 0 0 0 0 0 0 1\n"), HasSubstr(":1: expected a timestamp in seconds, found '1s'"));
  EXPECT_THAT(error("1 0 0 0 0 0 0 2\n"),
              HasSubstr(":1: expected a unit quaternion qx qy qz qw in fields 5-8, its norm is 2"));
  EXPECT_EQ(error("# only a comment\n\n"), path.string() + ": no poses (empty trajectory)");
  EXPECT_EQ(error(""), path.string() + ": no poses (empty trajectory)");
  EXPECT_EQ(ReadTumTrajectory(tmp / "absent.txt").status().code(), StatusCode::kNotFound);
}

TEST(TumTrajectory, AsWrittenKeepsRepeatedAndUnsortedRowsInFileOrder) {
  TempDir tmp;
  const fs::path path = tmp / "orb.txt";
  // ORB-SLAM after a reset: 2.0 s repeated, then back to 1.5 s.
  WriteText(path,
            "1.0 0 0 0 0 0 0 1\n"
            "2.0 1 0 0 0 0 0 1\n"
            "2.0 2 0 0 0 0 0 1\n"
            "1.5 3 0 0 0 0 0 1\n");
  EXPECT_THAT(ReadTumTrajectory(path).status().message(), HasSubstr(":3: timestamps must increase"));
  const Result<Trajectory> t = ReadTumTrajectory(path, "unknown", StampOrder::kAsWritten);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->size(), 4u);
  const std::vector<TimestampNs> stamps = {1'000'000'000, 2'000'000'000, 2'000'000'000, 1'500'000'000};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(t->poses[i].t_ns, stamps[i]) << i;
    EXPECT_EQ(t->poses[i].T_w_x.translation().x(), static_cast<double>(i)) << i;  // file order kept
  }
  // Everything else is checked as before.
  WriteText(path, "1.0 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 1\n");
  EXPECT_THAT(ReadTumTrajectory(path, "unknown", StampOrder::kAsWritten).status().message(),
              HasSubstr(path.string() + ":2: expected 8 fields"));
}

TEST(TumTrajectory, WriterRoundTripIsExact) {
  TempDir tmp;
  Trajectory traj;
  traj.frame = "body";
  const std::vector<long long> stamps = {1403715273262142976LL, 1403715273262142977LL, 1403715273999999999LL,
                                         1403715274000000000LL, 1403715275000000001LL};
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const double k = static_cast<double>(i);
    const Vector6d xi = (Vector6d() << 1.0 / 3.0 + k, -2.0 / 7.0, 1e-9 * k, 0.1 * k, -0.3, 2.9).finished();
    traj.poses.push_back({stamps[i], SE3d::Exp(xi)});
  }
  const fs::path path = tmp / "out.txt";
  ASSERT_TRUE(WriteTumTrajectory(path, traj).ok());
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator()), 1);
  const std::string text = testing::ReadText(path);
  EXPECT_THAT(text, HasSubstr("# timestamp tx ty tz qx qy qz qw"));
  EXPECT_THAT(text, HasSubstr("\n1403715273.262142976 "));
  EXPECT_THAT(text, HasSubstr("\n1403715274.000000000 "));

  const Result<Trajectory> back = ReadTumTrajectory(path, "body");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), traj.size());
  for (std::size_t i = 0; i < traj.size(); ++i) {
    EXPECT_EQ(back->poses[i].t_ns, traj.poses[i].t_ns);
    EXPECT_NEAR((back->poses[i].T_w_x.translation() - traj.poses[i].T_w_x.translation()).norm(), 0.0, 1e-9);
    EXPECT_NEAR(back->poses[i].T_w_x.unit_quaternion().angularDistance(traj.poses[i].T_w_x.unit_quaternion()), 0.0,
                1e-9);
    // Shortest round-trip formatting makes it exact in fact, up to the renormalisation of q.
    EXPECT_EQ(back->poses[i].T_w_x.translation(), traj.poses[i].T_w_x.translation());
  }

  Trajectory unordered = traj;
  std::swap(unordered.poses[0], unordered.poses[1]);
  EXPECT_THAT(WriteTumTrajectory(tmp / "bad.txt", unordered).message(), HasSubstr("non-increasing stamps"));
  EXPECT_FALSE(fs::exists(tmp / "bad.txt"));
}

TEST(TumTrajectory, RealFiles) {
  ATTSLAM_REQUIRE_SHARED_DATA(gt_path, "euroc_gt/V1_01_easy.txt");
  const Result<Trajectory> gt = ReadTumTrajectory(gt_path, "body");
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  EXPECT_EQ(gt->size(), 2895u);  // README table
  EXPECT_EQ(gt->poses[0].t_ns, 1403715273262140000LL);
  EXPECT_EQ(gt->poses[0].T_w_x.translation(), Eigen::Vector3d(0.878895, 2.1834, 0.948427));

  ATTSLAM_REQUIRE_SHARED_DATA(est_path, "trajectories/slambook2_ch4/estimated.txt");
  const Result<Trajectory> est = ReadTumTrajectory(est_path);
  ASSERT_TRUE(est.ok()) << est.status().ToString();
  EXPECT_EQ(est->size(), 612u);
  EXPECT_EQ(est->poses[1].t_ns, 1305031526707546950LL);  // "1305031526.70754695"
}

}  // namespace
}  // namespace attslam::io
