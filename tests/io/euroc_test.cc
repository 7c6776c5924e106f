#include "runtime/io/euroc.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/io/associate.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_data.h"

namespace attslam::io {
namespace {

using ::testing::HasSubstr;
using testing::MakeSyntheticEuroc;
using testing::TempDir;
using testing::WriteText;

constexpr long long kFirstNs = 1403715273262142976LL;
constexpr long long kLastNs = 1403715277962142976LL;

// T_BS of EuRoC cam0 as printed in sensor.yaml (row-major 4x4).
constexpr double kTbs[16] = {0.0148655429818,
                             -0.999880929698,
                             0.00414029679422,
                             -0.0216401454975,
                             0.999557249008,
                             0.0149672133247,
                             0.025715529948,
                             -0.064676986768,
                             -0.0257744366974,
                             0.00375618835797,
                             0.999660727178,
                             0.00981073058949,
                             0.0,
                             0.0,
                             0.0,
                             1.0};

TEST(EurocReader, ReadsMicroSequence) {
  ATTSLAM_REQUIRE_SHARED_DATA(dir, "euroc/V1_01_micro");
  const Result<EurocSequence> seq = ReadEuroc(dir);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  ASSERT_EQ(seq->frames.size(), 95u);
  EXPECT_EQ(seq->frames.front().t_ns, kFirstNs);
  EXPECT_EQ(seq->frames.back().t_ns, kLastNs);
  EXPECT_EQ(seq->frames[1].t_ns, 1403715273312143104LL);
  EXPECT_EQ(seq->frames[0].path.filename(), "1403715273262142976.png");

  const CameraCalibration& c = seq->camera;
  EXPECT_EQ(c.model, CameraModelType::kPinholeRadtan);
  EXPECT_EQ(c.width, 752);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.fx, 458.654);
  EXPECT_EQ(c.fy, 457.296);
  EXPECT_EQ(c.cx, 367.215);
  EXPECT_EQ(c.cy, 248.375);
  EXPECT_EQ(c.distortion[0], -0.28340811);
  EXPECT_EQ(c.distortion[1], 0.07395907);
  EXPECT_EQ(c.distortion[2], 0.00019359);
  EXPECT_EQ(c.distortion[3], 1.76187114e-05);
  EXPECT_EQ(c.rate_hz, 20.0);
  // The translation is kept as printed; the rotation is the nearest rotation to the printed block, which is
  // orthonormal to ~1e-11, so it matches to that level.
  const Eigen::Matrix4d T = c.T_b_c.matrix();
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(T(r, 3), kTbs[4 * r + 3]) << "row " << r;
    for (int col = 0; col < 3; ++col) EXPECT_NEAR(T(r, col), kTbs[4 * r + col], 1e-10) << r << "," << col;
  }

  ASSERT_TRUE(seq->ground_truth.has_value());
  const Trajectory& gt = *seq->ground_truth;
  EXPECT_EQ(gt.frame, "body");
  ASSERT_EQ(gt.size(), 115u);
  // First row: 1403715273262142976,0.878895,2.1834,0.948427,0.069433,-0.824237,-0.106942,-0.551702,...
  EXPECT_EQ(gt.poses.front().t_ns, 1403715273262142976LL);
  EXPECT_EQ(gt.poses.front().T_w_x.translation(), Eigen::Vector3d(0.878895, 2.1834, 0.948427));
  // Last row: 1403715278962142976,0.944931,2.21687,1.06269,0.077286,-0.807063,-0.0938051,-0.577821,...
  const StampedPose& last = gt.poses.back();
  EXPECT_EQ(last.t_ns, 1403715278962142976LL);
  EXPECT_EQ(last.T_w_x.translation(), Eigen::Vector3d(0.944931, 2.21687, 1.06269));
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.077286, -0.807063, -0.0938051, -0.577821).normalized();
  EXPECT_NEAR(last.T_w_x.unit_quaternion().angularDistance(q), 0.0, 1e-12);

  // Every frame has a ground-truth row within 256 ns (README): all associate, with poses at most a 256 ns
  // interpolation away from the nearest row (the camera is nearly still: sub-micrometre differences).
  const std::vector<std::optional<SE3d>> assoc = AssociateGroundTruth(seq->frames, gt, 1000);
  ASSERT_EQ(assoc.size(), 95u);
  int exact = 0;
  for (std::size_t i = 0; i < assoc.size(); ++i) {
    ASSERT_TRUE(assoc[i].has_value()) << "frame " << i;
    const std::optional<SE3d> nearest = GroundTruthAt(gt, seq->frames[i].t_ns, 256);
    ASSERT_TRUE(nearest.has_value());
    EXPECT_LT((assoc[i]->translation() - nearest->translation()).norm(), 1e-6);
    for (const StampedPose& p : gt.poses) exact += p.t_ns == seq->frames[i].t_ns;
  }
  EXPECT_EQ(exact, 77);  // facts.json: frames_with_exact_gt_stamp
  // With a tolerance below the 256 ns offsets only the 77 exact stamps associate.
  int associated = 0;
  for (const auto& p : AssociateGroundTruth(seq->frames, gt, 100)) associated += p.has_value();
  EXPECT_EQ(associated, 77);
}

TEST(EurocReader, AcceptsMav0FolderItselfAndLoadsImages) {
  ATTSLAM_REQUIRE_SHARED_DATA(dir, "euroc/V1_01_micro");
  const Result<EurocSequence> seq = ReadEuroc(dir / "mav0");
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->frames.size(), 95u);
  const Result<cv::Mat> image = seq->LoadImage(94);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->cols, 752);
  EXPECT_EQ(image->rows, 480);
  EXPECT_EQ(image->type(), CV_8UC1);
  EXPECT_GT(cv::mean(*image)[0], 10.0);  // a real frame, not a blank one
}

TEST(EurocReader, MissingDataCsv) {
  TempDir tmp;
  MakeSyntheticEuroc(tmp.path(), 2);
  std::filesystem::remove(tmp / "mav0/cam0/data.csv");
  const Result<EurocSequence> seq = ReadEuroc(tmp.path());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(seq.status().message(), HasSubstr((tmp / "mav0/cam0/data.csv").string()));
  EXPECT_THAT(seq.status().message(), HasSubstr("file not found"));
}

TEST(EurocReader, NotASequence) {
  TempDir tmp;
  const Result<EurocSequence> seq = ReadEuroc(tmp.path());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(seq.status().message(), HasSubstr("no mav0/ or cam0/"));
}

TEST(EurocReader, ListedImageAbsent) {
  TempDir tmp;
  MakeSyntheticEuroc(tmp.path(), 3);
  const std::string name = std::to_string(kFirstNs + 50000000LL) + ".png";
  std::filesystem::remove(tmp / "mav0/cam0/data" / name);
  const Result<EurocSequence> seq = ReadEuroc(tmp.path());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kNotFound);
  // Header is line 1, the second frame line 3.
  EXPECT_THAT(seq.status().message(), HasSubstr((tmp / "mav0/cam0/data.csv").string() + ":3: image '" + name +
                                                "' is listed but not found at "));
}

TEST(EurocReader, ImageTimestampsNotIncreasing) {
  TempDir tmp;
  MakeSyntheticEuroc(tmp.path(), 3);
  const std::string a = std::to_string(kFirstNs), b = std::to_string(kFirstNs + 50000000LL);
  WriteText(tmp / "mav0/cam0/data.csv", "#timestamp [ns],filename\n" + b + "," + b + ".png\n" + a + "," + a + ".png\n");
  const Result<EurocSequence> seq = ReadEuroc(tmp.path());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kParseError);
  EXPECT_THAT(seq.status().message(),
              HasSubstr("data.csv:3: timestamps must increase: " + a + " is not after " + b + " (line 2)"));
}

TEST(EurocReader, DataCsvBadRows) {
  TempDir tmp;
  MakeSyntheticEuroc(tmp.path(), 1);
  const std::filesystem::path csv = tmp / "mav0/cam0/data.csv";
  WriteText(csv, "#timestamp [ns],filename\n123,a.png,extra\n");
  EXPECT_THAT(ReadEurocImageList(csv, tmp.path()).status().message(),
              HasSubstr("data.csv:2: expected 2 columns 'timestamp [ns],filename', found 3"));
  WriteText(csv, "#timestamp [ns],filename\n\n12.5,a.png\n");
  EXPECT_THAT(ReadEurocImageList(csv, tmp.path()).status().message(),
              HasSubstr("data.csv:3: expected a timestamp in integer nanoseconds, found '12.5'"));
  WriteText(csv, "#timestamp [ns],filename\n");
  const Result<EurocSequence> empty = ReadEuroc(tmp.path());
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.status().message(), HasSubstr("data.csv: lists no images"));
}

TEST(EurocReader, SensorYamlWithoutIntrinsics) {
  TempDir tmp;
  MakeSyntheticEuroc(tmp.path(), 1);
  std::string yaml(testing::kEurocSensorYaml);
  const std::size_t at = yaml.find("intrinsics:");
  yaml.erase(at, yaml.find('\n', at) - at + 1);
  const std::filesystem::path path = tmp / "mav0/cam0/sensor.yaml";
  WriteText(path, yaml);
  const Result<EurocSequence> seq = ReadEuroc(tmp.path());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kParseError);
  EXPECT_THAT(seq.status().message(),
              HasSubstr(path.string() + ": missing field 'intrinsics' (expected [fu, fv, cu, cv])"));
}

TEST(EurocReader, SensorYamlBadValuesNameTheLine) {
  TempDir tmp;
  const std::filesystem::path path = tmp / "sensor.yaml";
  const auto replace = [&](std::string_view from, std::string_view to) {
    std::string yaml(testing::kEurocSensorYaml);
    yaml.replace(yaml.find(from), from.size(), to);
    WriteText(path, yaml);
    return ReadEurocCameraYaml(path).status().message();
  };
  // Line 18 holds the intrinsics, 19 the distortion model, 20 its coefficients, 16 the resolution, 10 the
  // second row of T_BS.
  EXPECT_THAT(replace("[458.654, 457.296, 367.215, 248.375]", "[458.654, 457.296, 367.215]"),
              HasSubstr(path.string() + ":18: intrinsics: expected 4 numbers [fu, fv, cu, cv], found 3"));
  EXPECT_THAT(replace("0.07395907", "abc"),
              HasSubstr(":20: distortion_coefficients[1]: expected a finite number, found 'abc'"));
  EXPECT_THAT(replace("radial-tangential", "fov"),
              HasSubstr(":19: distortion_model: expected 'radial-tangential' or 'equidistant', found 'fov'"));
  EXPECT_THAT(replace("0.999557249008", "nan"), HasSubstr(":10: T_BS.data[4]: expected a finite number, found 'nan'"));
  EXPECT_THAT(replace("0.999557249008", "0.5"), HasSubstr(":9: T_BS.data: the rotation block is not a rotation"));
  // A syntax error is yaml-cpp's, at the line where it notices (here the end of the file).
  EXPECT_THAT(replace("1.76187114e-05]", "1.76187114e-05"),
              HasSubstr(path.string() + ":21: end of sequence flow not found (yaml-cpp)"));
  EXPECT_THAT(replace("[752, 480]", "[752.5, 480]"),
              HasSubstr(":16: resolution: expected two positive integers [width, height], found 752.5"));
  EXPECT_THAT(replace("458.654,", "-458.654,"), HasSubstr(path.string() + ": camera.fx: must be > 0"));
  // Equidistant is accepted.
  EXPECT_EQ(replace("radial-tangential", "equidistant"), "");
  EXPECT_EQ(ReadEurocCameraYaml(path)->model, CameraModelType::kEquidistant);
}

// sensor.yaml as EuRoC ships it (a comment on the first line) and as copies made for OpenCV readers have it
// (%YAML:1.0 first, as ../shared/data's): yaml-cpp reads both to the same calibration. cv::FileStorage refuses the
// first ("Input file is invalid"), which is why the reader does not use it.
TEST(EurocReader, SensorYamlWithAndWithoutTheOpenCvDirective) {
  TempDir tmp;
  WriteText(tmp / "plain.yaml", testing::kEurocSensorYaml);
  WriteText(tmp / "opencv.yaml", "%YAML:1.0\n" + std::string(testing::kEurocSensorYaml));
  const Result<CameraCalibration> plain = ReadEurocCameraYaml(tmp / "plain.yaml");
  const Result<CameraCalibration> opencv = ReadEurocCameraYaml(tmp / "opencv.yaml");
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  ASSERT_TRUE(opencv.ok()) << opencv.status().ToString();
  for (const CameraCalibration* c : {&*plain, &*opencv}) {
    EXPECT_EQ(c->model, CameraModelType::kPinholeRadtan);
    EXPECT_EQ(c->width, 752);
    EXPECT_EQ(c->height, 480);
    EXPECT_EQ(c->rate_hz, 20.0);
    EXPECT_EQ(c->fx, 458.654);
    EXPECT_EQ(c->cy, 248.375);
    EXPECT_EQ(c->distortion[3], 1.76187114e-05);
    EXPECT_EQ(c->T_b_c.translation(), Eigen::Vector3d(kTbs[3], kTbs[7], kTbs[11]));
  }
  EXPECT_EQ(plain->T_b_c.matrix(), opencv->T_b_c.matrix());
  // Lines count the directive: the intrinsics are on line 18 of the plain file and 19 of the other.
  std::string bad(testing::kEurocSensorYaml);
  bad.replace(bad.find("[458.654, 457.296, 367.215, 248.375]"), 36, "[458.654, 457.296, 367.215]");
  WriteText(tmp / "plain.yaml", bad);
  WriteText(tmp / "opencv.yaml", "%YAML:1.0\n" + bad);
  EXPECT_THAT(ReadEurocCameraYaml(tmp / "plain.yaml").status().message(), HasSubstr("plain.yaml:18: intrinsics"));
  EXPECT_THAT(ReadEurocCameraYaml(tmp / "opencv.yaml").status().message(), HasSubstr("opencv.yaml:19: intrinsics"));
}

TEST(EurocReader, SensorYamlStructureErrorsNameTheFileAndLine) {
  TempDir tmp;
  const std::filesystem::path path = tmp / "sensor.yaml";
  const auto read = [&](std::string_view text) {
    WriteText(path, text);
    return ReadEurocCameraYaml(path).status();
  };
  const auto replaced = [&](std::string_view from, std::string_view to) {
    std::string yaml(testing::kEurocSensorYaml);
    yaml.replace(yaml.find(from), from.size(), to);
    return read(yaml).message();
  };
  const std::string p = path.string();
  EXPECT_THAT(read("camera_model: pinhole\ncamera_model: pinhole\n").message(),
              HasSubstr(p + ":2: duplicate key 'camera_model'"));
  EXPECT_THAT(replaced("  rows: 4\n", "  rows: 4\n  rows: 4\n"), HasSubstr(p + ":9: duplicate key 'rows'"));
  EXPECT_THAT(read("just text\n").message(), HasSubstr(p + ":1: expected a map of sensor fields"));
  EXPECT_THAT(read("").message(), HasSubstr("expected a map of sensor fields (camera_model, intrinsics, ...), "
                                            "found an empty value"));
  EXPECT_THAT(replaced("[458.654, 457.296, 367.215, 248.375]", "{fu: 458.654}"),
              HasSubstr(p + ":18: intrinsics: expected a list [fu, fv, cu, cv], found a map"));
  EXPECT_THAT(replaced("camera_model: pinhole", "camera_model: [pinhole]"),
              HasSubstr(p + ":17: camera_model: expected a text value, found a list"));
  EXPECT_THAT(replaced("  rows: 4", "  rows: four"), HasSubstr(p + ":8: T_BS.rows: expected an integer, found 'four'"));
  EXPECT_THAT(replaced("T_BS:\n", "T_BS: 1\nX:\n"), HasSubstr(p + ":6: T_BS: expected a map"));
  // Syntax errors are yaml-cpp's, with its line.
  const Status tab = read("T_BS:\n\tcols: 4\n");
  EXPECT_EQ(tab.code(), StatusCode::kParseError);
  EXPECT_THAT(tab.message(), HasSubstr(p + ":2: "));
  EXPECT_THAT(tab.message(), HasSubstr("(yaml-cpp)"));
  EXPECT_THAT(read("a: [1, 2\nb: 3\n").message(), HasSubstr("(yaml-cpp)"));
  EXPECT_EQ(ReadEurocCameraYaml(tmp / "absent.yaml").status().code(), StatusCode::kNotFound);
}

// Crashes of tests/fuzz/euroc_sensor_yaml_fuzzer (inputs in its corpus: yaml_alias_*.yaml): aliases make the
// document a graph. A list that holds itself made the duplicate-key walk recurse until the stack overflowed, and
// aliases of aliases made it take 4^n steps (a timeout); the walk now stops at 16 levels and 10000 nodes, with the
// line of the node where it stopped.
TEST(EurocReader, SensorYamlRecursiveAndExpandingAliasesAreErrors) {
  TempDir tmp;
  const std::filesystem::path path = tmp / "sensor.yaml";
  const auto read = [&](std::string_view text) {
    WriteText(path, text);
    return ReadEurocCameraYaml(path).status();
  };
  const std::string p = path.string();
  const Status cycle = read("camera_model: pinhole\nT_BS: &a [*a]\n");
  EXPECT_EQ(cycle.code(), StatusCode::kParseError);
  EXPECT_THAT(cycle.message(), HasSubstr(p + ":2: nested deeper than 16 levels (an alias inside its own anchor?)"));
  EXPECT_THAT(read("&m {camera_model: *m}\n").message(), HasSubstr("nested deeper than 16 levels"));

  // 10 values, then each line 4 aliases of the line above: 10 * 4^7 = 163840 values on line 8.
  std::string bomb = "a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i <= 7; ++i) {
    const std::string prev = "*a" + std::to_string(i - 1);
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [" + prev + ", " + prev + ", " + prev + ", " +
            prev + "]\n";
  }
  const Status expanding = read(bomb);
  EXPECT_EQ(expanding.code(), StatusCode::kParseError);
  EXPECT_THAT(expanding.message(), HasSubstr("more than 10000 values (aliases that expand to each other?)"));

  // An alias that does not recurse is still fine, and the real file stays within both limits.
  std::string aliased(testing::kEurocSensorYaml);
  aliased.replace(aliased.find("rate_hz: 20"), 11, "rate_hz: &r 20\nrate_copy: *r");
  WriteText(path, aliased);
  const Result<CameraCalibration> cam = ReadEurocCameraYaml(path);
  ASSERT_TRUE(cam.ok()) << cam.status().ToString();
  EXPECT_EQ(cam->rate_hz, 20.0);
}

TEST(EurocReader, GroundTruthBadRows) {
  TempDir tmp;
  const std::filesystem::path gt = tmp / "data.csv";
  const std::string header = "#timestamp,px,py,pz,qw,qx,qy,qz,vx,vy,vz,bwx,bwy,bwz,bax,bay,baz\n";
  const std::string zeros = ",0,0,0,0,0,0,0,0,0\n";
  WriteText(gt, header + "100,1,2,3,1,0,0,0" + zeros + "200,1,nan,3,1,0,0,0" + zeros);
  Result<Trajectory> r = ReadEurocGroundTruth(gt);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr(gt.string() + ":3: column 3: expected a finite number, found 'nan'"));

  WriteText(gt, header + "100,1,2,3,1,0,0,0" + zeros + "200,1,2,3,1,0,0,0,0,0\n");
  r = ReadEurocGroundTruth(gt);
  EXPECT_THAT(r.status().message(), HasSubstr(gt.string() + ":3: expected 17 columns"));
  EXPECT_THAT(r.status().message(), HasSubstr("found 10"));

  WriteText(gt, header + "200,1,2,3,1,0,0,0" + zeros + "100,1,2,3,1,0,0,0" + zeros);
  r = ReadEurocGroundTruth(gt);
  EXPECT_THAT(r.status().message(),
              HasSubstr(gt.string() + ":3: timestamps must increase: 100 is not after 200 (line 2)"));

  WriteText(gt, header + "100,1,2,3,0.5,0,0,0" + zeros);
  EXPECT_THAT(ReadEurocGroundTruth(gt).status().message(), HasSubstr(":2: expected a unit quaternion"));

  WriteText(gt, header);
  r = ReadEurocGroundTruth(gt);
  EXPECT_THAT(r.status().message(), HasSubstr(gt.string() + ": no ground-truth rows (empty trajectory)"));

  // The 8-column pose-only layout reads.
  WriteText(gt, "100,1,2,3,1,0,0,0\n200,4,5,6,0,1,0,0\n");
  r = ReadEurocGroundTruth(gt);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->poses[1].T_w_x.translation(), Eigen::Vector3d(4, 5, 6));
}

TEST(EurocReader, EstimateCsvAndRowsAsWritten) {
  TempDir tmp;
  const std::filesystem::path csv = tmp / "est.csv";
  // An EuRoC-style estimate: 8 columns with ", " separators, the quaternion w first; the third row goes back.
  WriteText(csv,
            "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n"
            "1403715273262142976, 1, 2, 3, 1, 0, 0, 0\n"
            "1403715273312142976, 4, 5, 6, 0, 1, 0, 0\n"
            "1403715273312142976, 7, 8, 9, 0, 0, 1, 0\n"
            "1403715273300000000, 1, 1, 1, 0, 0, 0, 1\n");
  EXPECT_THAT(ReadEurocGroundTruth(csv).status().message(), HasSubstr(csv.string() + ":4: timestamps must increase"));
  const Result<Trajectory> r = ReadEurocGroundTruth(csv, StampOrder::kAsWritten);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 4u);
  EXPECT_EQ(r->poses[0].t_ns, 1403715273262142976LL);
  EXPECT_EQ(r->poses[2].t_ns, 1403715273312142976LL);
  EXPECT_EQ(r->poses[3].t_ns, 1403715273300000000LL);
  EXPECT_EQ(r->poses[2].T_w_x.translation(), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(r->poses[1].T_w_x.unit_quaternion().coeffs(), Eigen::Vector4d(1, 0, 0, 0));  // x y z w: q_RS_x = 1
  EXPECT_EQ(r->poses[3].T_w_x.unit_quaternion().coeffs(), Eigen::Vector4d(0, 0, 1, 0));
}

TEST(EurocReader, GroundTruthErrorPropagatesFromReadEuroc) {
  TempDir tmp;
  MakeSyntheticEuroc(tmp.path(), 2);
  const std::filesystem::path gt = tmp / "mav0/state_groundtruth_estimate0/data.csv";
  WriteText(gt, "1,2,3\n");
  const Result<EurocSequence> seq = ReadEuroc(tmp.path());
  ASSERT_FALSE(seq.ok());
  EXPECT_THAT(seq.status().message(), HasSubstr(gt.string() + ":1: expected 17 columns"));
}

TEST(EurocReader, SyntheticSequenceWithCrlfLines) {
  TempDir tmp;
  MakeSyntheticEuroc(tmp.path(), 4);
  const Result<EurocSequence> seq = ReadEuroc(tmp.path());
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  ASSERT_EQ(seq->frames.size(), 4u);
  EXPECT_EQ(seq->frames[3].t_ns, kFirstNs + 150000000LL);
  ASSERT_TRUE(seq->ground_truth.has_value());
  EXPECT_EQ(seq->ground_truth->poses[3].T_w_x.translation(), Eigen::Vector3d(0.3, 2, 3));
  const Result<cv::Mat> image = seq->LoadImage(2);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(cv::norm(*image, testing::TestImage(752, 480, 2), cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace attslam::io

namespace attslam::io {
namespace {

// Ground truth 0 s: identity; 1 s: translated by (2, 0, 0) and rotated 90 degrees about z; 3 s: identity.
Trajectory ThreeSamples() {
  Trajectory gt;
  gt.poses.push_back({0, SE3d()});
  gt.poses.push_back({1000000000LL, SE3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                                         Eigen::Vector3d(2, 0, 0))});
  gt.poses.push_back({3000000000LL, SE3d()});
  return gt;
}

TEST(AssociateGroundTruth, InterpolatesWithSlerpBetweenBracketingSamples) {
  const Trajectory gt = ThreeSamples();
  // t = 0.25 s between samples 0 and 1 s, both within 1 s: s = 0.25, p = (0.5, 0, 0), rotation 22.5 degrees.
  const std::optional<SE3d> p = GroundTruthAt(gt, 250000000LL, 1000000000LL);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR((p->translation() - Eigen::Vector3d(0.5, 0, 0)).norm(), 0.0, 1e-15);
  const Eigen::AngleAxisd aa(p->unit_quaternion());
  EXPECT_NEAR(aa.angle(), M_PI / 8, 1e-12);
  EXPECT_NEAR(aa.axis().z(), 1.0, 1e-12);
  // An exact stamp returns the sample itself.
  EXPECT_EQ(GroundTruthAt(gt, 1000000000LL, 0)->translation(), Eigen::Vector3d(2, 0, 0));
}

TEST(AssociateGroundTruth, NearestWhenOnlyOneSideIsCloseAndNothingOutside) {
  const Trajectory gt = ThreeSamples();
  // t = 1.2 s: sample 1 s is 0.2 s away, sample 3 s is 1.8 s away; with max dt 0.5 s only the nearest counts.
  const std::optional<SE3d> near1 = GroundTruthAt(gt, 1200000000LL, 500000000LL);
  ASSERT_TRUE(near1.has_value());
  EXPECT_EQ(near1->translation(), Eigen::Vector3d(2, 0, 0));
  // t = 2 s: both samples 1 s away; with max dt 0.5 s there is none, with 1 s the midpoint.
  EXPECT_FALSE(GroundTruthAt(gt, 2000000000LL, 500000000LL).has_value());
  const std::optional<SE3d> mid = GroundTruthAt(gt, 2000000000LL, 1000000000LL);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR((mid->translation() - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(Eigen::AngleAxisd(mid->unit_quaternion()).angle(), M_PI / 4, 1e-12);
  // Before the first and after the last sample: the end sample within max dt, else nothing.
  EXPECT_TRUE(GroundTruthAt(gt, -100, 100).has_value());
  EXPECT_FALSE(GroundTruthAt(gt, -101, 100).has_value());
  EXPECT_TRUE(GroundTruthAt(gt, 3000000100LL, 100).has_value());
  EXPECT_FALSE(GroundTruthAt(gt, 3000000101LL, 100).has_value());
  EXPECT_FALSE(GroundTruthAt(Trajectory{}, 0, 100).has_value());

  const std::vector<std::optional<SE3d>> all =
      AssociateGroundTruth(std::vector<TimestampNs>{-5, 500000000LL, 2000000000LL, 4000000000LL}, gt, 600000000LL);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_TRUE(all[0].has_value());
  EXPECT_TRUE(all[1].has_value());
  EXPECT_FALSE(all[2].has_value());
  EXPECT_FALSE(all[3].has_value());
}

}  // namespace
}  // namespace attslam::io
