#include "runtime/io/euroc_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "runtime/io/euroc.h"
#include "tests/io/io_test_util.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::TempDir;
using testing::TestImage;

// A calibration whose numbers need all 17 significant digits, to catch any lossy formatting.
CameraCalibration OddCamera() {
  CameraCalibration c;
  c.width = 64;
  c.height = 48;
  c.fx = 100.0 / 3.0;
  c.fy = 0.1 + 0.2;
  c.cx = 31.123456789012345;
  c.cy = 23.987654321098765;
  c.distortion = {-0.28340811, 1.0 / 7.0, 1e-17, -2.5e-5};
  c.rate_hz = 30.000000000000004;
  c.T_b_c = SE3d(Eigen::Quaterniond(0.3, -0.1, 0.7, 0.2).normalized(), Eigen::Vector3d(0.1, -1.0 / 3.0, 2e-9));
  return c;
}

std::vector<StampedPose> OddPoses(int n) {
  std::vector<StampedPose> poses;
  for (int i = 0; i < n; ++i) {
    const Vector6d xi = (Vector6d() << 0.1 * i, -0.2 / (i + 1), 1.0 / 3.0, 0.3 * i, 0.01, -0.7).finished();
    poses.push_back({1000000007LL * (i + 1), SE3d::Exp(xi)});
  }
  return poses;
}

TEST(EurocWriter, RoundTripThroughReader) {
  TempDir tmp;
  const fs::path root = tmp / "seq";
  const CameraCalibration cam = OddCamera();
  Result<EurocWriter> writer = EurocWriter::Create(root, cam);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  const std::vector<StampedPose> poses = OddPoses(5);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(writer->AddFrame(poses[static_cast<std::size_t>(i)].t_ns, TestImage(64, 48, i)).ok());
    ASSERT_TRUE(writer->AddGroundTruth(poses[static_cast<std::size_t>(i)]).ok());
  }
  // The folder is not there until Commit().
  EXPECT_FALSE(fs::exists(root));
  EXPECT_TRUE(fs::exists(writer->staging() / "mav0/cam0/data"));
  const fs::path staging = writer->staging();
  const Status committed = writer->Commit();
  ASSERT_TRUE(committed.ok()) << committed.ToString();
  EXPECT_FALSE(fs::exists(staging));

  const Result<EurocSequence> seq = ReadEuroc(root);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  ASSERT_EQ(seq->frames.size(), 5u);
  const CameraCalibration& c = seq->camera;
  EXPECT_EQ(c.model, cam.model);
  EXPECT_EQ(c.width, cam.width);
  EXPECT_EQ(c.height, cam.height);
  EXPECT_EQ(c.fx, cam.fx);
  EXPECT_EQ(c.fy, cam.fy);
  EXPECT_EQ(c.cx, cam.cx);
  EXPECT_EQ(c.cy, cam.cy);
  EXPECT_EQ(c.distortion, cam.distortion);
  EXPECT_EQ(c.rate_hz, cam.rate_hz);
  EXPECT_EQ(c.T_b_c.translation(), cam.T_b_c.translation());
  // The rotation goes through a printed matrix and back to a quaternion: exact up to rounding.
  EXPECT_LT(c.T_b_c.unit_quaternion().angularDistance(cam.T_b_c.unit_quaternion()), 1e-15);

  ASSERT_TRUE(seq->ground_truth.has_value());
  ASSERT_EQ(seq->ground_truth->size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(seq->frames[i].t_ns, poses[i].t_ns);
    EXPECT_EQ(seq->ground_truth->poses[i].t_ns, poses[i].t_ns);
    EXPECT_EQ(seq->ground_truth->poses[i].T_w_x.translation(), poses[i].T_w_x.translation());
    EXPECT_LT(seq->ground_truth->poses[i].T_w_x.unit_quaternion().angularDistance(poses[i].T_w_x.unit_quaternion()),
              1e-15);
    const Result<cv::Mat> image = seq->LoadImage(i);
    ASSERT_TRUE(image.ok()) << image.status().ToString();
    EXPECT_EQ(cv::norm(*image, TestImage(64, 48, static_cast<int>(i)), cv::NORM_INF), 0.0) << "frame " << i;
  }
}

TEST(EurocWriter, ImageCallbackAndNoGroundTruth) {
  TempDir tmp;
  const fs::path root = tmp / "seq";
  Result<EurocWriter> writer = EurocWriter::Create(root, OddCamera());
  ASSERT_TRUE(writer.ok());
  const Status added = writer->AddFrame(10, [](const fs::path& path) {
    return cv::imwrite(path.string(), TestImage(64, 48, 9)) ? Status::Ok() : Status::IoError("imwrite");
  });
  ASSERT_TRUE(added.ok()) << added.ToString();
  // A callback that fails passes its error through; one that writes nothing is caught.
  EXPECT_EQ(writer->AddFrame(20, [](const fs::path&) { return Status::IoError("disk full"); }).message(), "disk full");
  EXPECT_THAT(writer->AddFrame(30, [](const fs::path&) { return Status::Ok(); }).message(), HasSubstr("wrote no file"));
  ASSERT_TRUE(writer->Commit().ok());
  const Result<EurocSequence> seq = ReadEuroc(root);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->frames.size(), 1u);
  EXPECT_FALSE(seq->ground_truth.has_value());
}

TEST(EurocWriter, RejectsBadInputAndLeavesNothingBehind) {
  TempDir tmp;
  const fs::path root = tmp / "seq";
  fs::path staging;
  {
    Result<EurocWriter> writer = EurocWriter::Create(root, OddCamera());
    ASSERT_TRUE(writer.ok());
    staging = writer->staging();
    EXPECT_THAT(writer->AddFrame(5, TestImage(32, 48, 0)).message(), HasSubstr("is 32x48, expected 64x48"));
    EXPECT_THAT(writer->AddFrame(5, cv::Mat(48, 64, CV_8UC3)).message(), HasSubstr("8-bit single-channel"));
    ASSERT_TRUE(writer->AddFrame(5, TestImage(64, 48, 0)).ok());
    EXPECT_THAT(writer->AddFrame(5, TestImage(64, 48, 0)).message(), HasSubstr("frame stamps must increase"));
    ASSERT_TRUE(writer->AddGroundTruth(StampedPose{7, SE3d()}).ok());
    EXPECT_THAT(writer->AddGroundTruth(StampedPose{6, SE3d()}).message(),
                HasSubstr("ground-truth stamps must increase"));
    EXPECT_TRUE(fs::exists(staging));
    // Destroyed without Commit().
  }
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_FALSE(fs::exists(root));
  EXPECT_TRUE(fs::is_empty(tmp.path()));

  Result<EurocWriter> empty = EurocWriter::Create(root, OddCamera());
  ASSERT_TRUE(empty.ok());
  EXPECT_THAT(empty->Commit().message(), HasSubstr("no frames"));
  EXPECT_TRUE(fs::is_empty(tmp.path()));
  EXPECT_THAT(empty->AddFrame(1, TestImage(64, 48, 0)).message(), HasSubstr("already committed"));

  CameraCalibration bad = OddCamera();
  bad.fx = -1;
  EXPECT_THAT(EurocWriter::Create(root, bad).status().message(), HasSubstr("camera.fx"));
}

TEST(EurocWriter, ExistingDestination) {
  TempDir tmp;
  const fs::path root = tmp / "seq";
  fs::create_directories(root / "old");
  EXPECT_THAT(EurocWriter::Create(root, OddCamera()).status().message(), HasSubstr("destination exists"));
  EurocWriterOptions options;
  options.overwrite = true;
  Result<EurocWriter> writer = EurocWriter::Create(root, OddCamera(), options);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer->AddFrame(1, TestImage(64, 48, 1)).ok());
  ASSERT_TRUE(writer->Commit().ok());
  EXPECT_FALSE(fs::exists(root / "old"));
  EXPECT_TRUE(ReadEuroc(root).ok());
}

TEST(EurocWriter, SensorYamlIsEurocLayout) {
  const std::string yaml = FormatEurocCameraYaml(OddCamera(), "synthetic: \"cam0\"");
  EXPECT_THAT(yaml, HasSubstr("T_BS:\n  cols: 4\n  rows: 4\n  data: ["));
  EXPECT_THAT(yaml, HasSubstr(",\n         0, 0, 0, 1]\n"));
  EXPECT_THAT(yaml, ::testing::Not(HasSubstr(" \n")));  // no trailing blanks
  EXPECT_THAT(yaml, HasSubstr("resolution: [64, 48]\n"));
  EXPECT_THAT(yaml, HasSubstr("camera_model: pinhole\n"));
  EXPECT_THAT(yaml, HasSubstr("intrinsics: [33.333333333333336, 0.30000000000000004, 31.123456789012344, "
                              "23.987654321098766]"));
  EXPECT_THAT(yaml, HasSubstr("distortion_model: radial-tangential\n"));
  EXPECT_THAT(yaml, HasSubstr("comment: \"synthetic: \\\"cam0\\\"\"\n"));
}

}  // namespace
}  // namespace attslam::io
