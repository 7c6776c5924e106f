#include "runtime/io/sequence.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "runtime/io/associate.h"
#include "runtime/io/tum.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_data.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::MakeSyntheticEuroc;
using testing::TempDir;
using testing::WriteText;

const fs::path kEurocSettings = fs::path(ATTSLAM_IO_TEST_DATA) / "EuRoC.yaml";

// A TUM RGB-D folder with `n` 640x480 frames at 30 Hz and a ground truth at 100 Hz.
void MakeTumRgbd(const fs::path& root, int n) {
  fs::create_directories(root / "rgb");
  std::string rgb = "# color images\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp filename\n";
  for (int i = 0; i < n; ++i) {
    const std::string stamp = "1305031102." + std::to_string(175304 + 33333 * i);
    ASSERT_TRUE(cv::imwrite((root / "rgb" / (stamp + ".png")).string(), testing::TestImage(640, 480, i)));
    rgb += stamp + " rgb/" + stamp + ".png\n";
  }
  WriteText(root / "rgb.txt", rgb);
  std::string gt = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  for (int i = 0; i < 4 * n; ++i) {
    gt += "1305031102." + std::to_string(160000 + 10000 * i) + " " + std::to_string(0.01 * i) + " 0 0 0 0 0 1\n";
  }
  WriteText(root / "groundtruth.txt", gt);
}

// TUM1.yaml-like settings without an image size (ORB-SLAM2 then takes it from the images).
constexpr std::string_view kTumSettings = R"(%YAML:1.0
Camera.fx: 517.306408
Camera.fy: 516.469215
Camera.cx: 318.643040
Camera.cy: 255.313989
Camera.k1: 0.262383
Camera.k2: -0.953104
Camera.p1: -0.005358
Camera.p2: 0.002628
Camera.k3: 0.0
Camera.fps: 30.0
Camera.RGB: 1
ORBextractor.nFeatures: 1000
ORBextractor.scaleFactor: 1.2
ORBextractor.nLevels: 8
ORBextractor.iniThFAST: 20
ORBextractor.minThFAST: 7
)";

TEST(OpenSequence, EurocMicro) {
  ATTSLAM_REQUIRE_SHARED_DATA(dir, "euroc/V1_01_micro");
  const Result<Sequence> seq = OpenSequence(dir);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->layout, DatasetLayout::kEuroc);
  EXPECT_EQ(seq->frames.size(), 95u);
  EXPECT_EQ(seq->camera.fx, 458.654);
  EXPECT_FALSE(seq->orb.has_value());
  ASSERT_TRUE(seq->ground_truth.has_value());
  EXPECT_EQ(seq->ground_truth->frame, "body");
  for (const auto& pose : AssociateGroundTruth(seq->stamps(), *seq->ground_truth, 1000)) EXPECT_TRUE(pose.has_value());
  ASSERT_TRUE(seq->LoadImage(0).ok());

  // With ORB-SLAM2's EuRoC.yaml: same intrinsics, the extrinsics from sensor.yaml, ORB options from the file.
  OpenSequenceOptions options;
  options.settings = kEurocSettings;
  const Result<Sequence> with = OpenSequence(dir, options);
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  EXPECT_EQ(with->camera.fx, 458.654);
  EXPECT_EQ(with->camera.distortion, seq->camera.distortion);
  EXPECT_EQ(with->camera.T_b_c.translation(), seq->camera.T_b_c.translation());
  ASSERT_TRUE(with->orb.has_value());
  EXPECT_EQ(with->orb->features, 1000);
  EXPECT_EQ(with->calibration_source, kEurocSettings.string());
}

TEST(OpenSequence, TumRgbdNeedsSettings) {
  TempDir tmp;
  MakeTumRgbd(tmp.path(), 3);
  const Result<Sequence> none = OpenSequence(tmp.path());
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(none.status().message(), HasSubstr("has no camera calibration: pass a settings file"));

  WriteText(tmp / "TUM1.yaml", kTumSettings);
  OpenSequenceOptions options;
  options.settings = tmp / "TUM1.yaml";
  const Result<Sequence> seq = OpenSequence(tmp.path(), options);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->layout, DatasetLayout::kTumRgbd);
  ASSERT_EQ(seq->frames.size(), 3u);
  EXPECT_EQ(seq->frames[1].t_ns, 1305031102208637000LL);
  EXPECT_EQ(seq->camera.width, 640);  // from the images
  EXPECT_EQ(seq->camera.height, 480);
  EXPECT_EQ(seq->camera.fx, 517.306408);
  ASSERT_TRUE(seq->ground_truth.has_value());
  EXPECT_EQ(seq->ground_truth->frame, "camera");
  EXPECT_EQ(seq->ground_truth->size(), 12u);
  const Result<cv::Mat> image = seq->LoadImage(2);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(cv::norm(*image, testing::TestImage(640, 480, 2), cv::NORM_INF), 0.0);

  // Frame 1 at .208637 s lies between gt samples .200000 and .210000: interpolated x = 0.04 + 0.8637 * 0.01.
  const auto gt = AssociateGroundTruth(seq->frames, *seq->ground_truth, 20000000);
  ASSERT_TRUE(gt[1].has_value());
  EXPECT_NEAR(gt[1]->translation().x(), 0.04 + 0.8637 * 0.01, 1e-12);
}

TEST(OpenSequence, TumRgbdImageListErrors) {
  TempDir tmp;
  MakeTumRgbd(tmp.path(), 2);
  WriteText(tmp / "rgb.txt", "# header\n1.0 rgb/a.png\n");
  OpenSequenceOptions options;
  options.settings = tmp / "TUM1.yaml";
  WriteText(*options.settings, kTumSettings);
  EXPECT_THAT(OpenSequence(tmp.path(), options).status().message(),
              HasSubstr((tmp / "rgb.txt").string() + ":2: image 'rgb/a.png' is listed but not found"));
  WriteText(tmp / "rgb.txt", "# header\n");
  EXPECT_THAT(OpenSequence(tmp.path(), options).status().message(), HasSubstr("rgb.txt: lists no images"));
  WriteText(tmp / "rgb.txt",
            "1305031102.208637 rgb/1305031102.208637.png\n1305031102.175304 rgb/1305031102.175304.png\n");
  EXPECT_THAT(ReadTumImageList(tmp / "rgb.txt", tmp.path()).status().message(),
              HasSubstr("rgb.txt:2: timestamps must increase: 1305031102.175304000 s is not after "
                        "1305031102.208637000 s (line 1)"));
  WriteText(tmp / "rgb.txt", "1305031102.175304 rgb/1305031102.175304.png extra\n");
  EXPECT_THAT(ReadTumImageList(tmp / "rgb.txt", tmp.path()).status().message(),
              HasSubstr("rgb.txt:1: expected 2 fields 'timestamp filename', found 3"));
}

TEST(OpenSequence, FoldersWithoutImagesOrCalibration) {
  TempDir tmp;
  EXPECT_THAT(OpenSequence(tmp.path()).status().message(), HasSubstr("no images found: expected a EuRoC/ASL sequence"));
  EXPECT_EQ(OpenSequence(tmp / "absent").status().code(), StatusCode::kNotFound);
  fs::create_directories(tmp / "mav0" / "imu0");
  EXPECT_THAT(OpenSequence(tmp.path()).status().message(), HasSubstr("EuRoC folder without mav0/cam0/"));

  TempDir euroc;
  MakeSyntheticEuroc(euroc.path(), 2);
  fs::remove(euroc / "mav0/cam0/sensor.yaml");
  const Result<Sequence> seq = OpenSequence(euroc.path());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(seq.status().message(), HasSubstr((euroc / "mav0/cam0/sensor.yaml").string() + ": file not found"));
}

TEST(OpenSequence, SettingsSizeMustMatchTheImages) {
  TempDir tmp;
  MakeSyntheticEuroc(tmp.path(), 1);
  std::string settings(kTumSettings);
  settings += "Camera.width: 640\nCamera.height: 480\n";
  WriteText(tmp / "s.yaml", settings);
  OpenSequenceOptions options;
  options.settings = tmp / "s.yaml";
  EXPECT_THAT(OpenSequence(tmp.path(), options).status().message(),
              HasSubstr("Camera.width x Camera.height = 640x480 but the dataset's images are 752x480"));
}

}  // namespace
}  // namespace attslam::io
