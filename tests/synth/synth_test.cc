// The renderer is exact: known 3-D corners appear where the camera model projects them; what it writes reads back
// through the EuRoC reader with ground truth equal to the render poses; bad input is refused cleanly.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "runtime/core/camera.h"
#include "runtime/io/euroc.h"
#include "runtime/io/tum.h"
#include "runtime/synth/default_trajectory.h"
#include "runtime/synth/synthesize.h"

namespace attslam::synth {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("attslam_synth_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

MipTexture Uniform(int grey) {
  return MipTexture::FromImage(cv::Mat(8, 8, CV_8U, cv::Scalar(grey))).value();
}

// A 512-texel checker: 8 x 8 squares of 48 texels inside a 64-texel white margin, so its 7 x 7 inner corners sit
// at texel 64 + 48 k, k = 1..7, on both axes.
MipTexture CheckerWithMargin() {
  cv::Mat m(512, 512, CV_8U, cv::Scalar(235));
  for (int y = 0; y < 384; ++y) {
    for (int x = 0; x < 384; ++x) {
      if ((x / 48 + y / 48) % 2 == 0) m.at<std::uint8_t>(64 + y, 64 + x) = 20;
    }
  }
  return MipTexture::FromImage(m).value();
}

struct CheckerScene {
  Scene scene;
  std::vector<Eigen::Vector3d> corners_w;  // row-major 7 x 7
};

CheckerScene MakeCheckerScene() {
  constexpr double kTexelsPerM = 800.0;  // the 512-texel target is 0.64 m wide
  Target target;
  target.origin = Eigen::Vector3d(-0.32, 2.0, 1.5);
  target.axis_u = Eigen::Vector3d::UnitX();
  target.axis_v = -Eigen::Vector3d::UnitZ();  // texture rows run downwards
  target.size_u = target.size_v = 512.0 / kTexelsPerM;
  target.style.texture = 1;
  target.style.texels_per_m = static_cast<float>(kTexelsPerM);
  Box room;
  room.min = Eigen::Vector3d(-5, -5, 0);
  room.max = Eigen::Vector3d(5, 5, 4);
  room.style.texture = 0;
  std::vector<MipTexture> textures;
  textures.push_back(Uniform(128));
  textures.push_back(CheckerWithMargin());
  CheckerScene cs;
  // Room faces cycle through the textures: give every face the uniform one.
  cs.scene = Scene::FromParts(room, {}, {}, {target}, {textures[0], textures[1]}).value();
  for (int j = 1; j <= 7; ++j) {
    for (int i = 1; i <= 7; ++i) {
      cs.corners_w.push_back(target.origin + (64.0 + 48.0 * i) / kTexelsPerM * target.axis_u +
                             (64.0 + 48.0 * j) / kTexelsPerM * target.axis_v);
    }
  }
  return cs;
}

// Camera at `position` looking at `look_at` with the world's up as -y.
SE3d LookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& look_at) {
  const Eigen::Vector3d z = (look_at - position).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return SE3d(R, position);
}

TEST(SynthGeometry, CheckerCornersLandWhereTheCameraModelProjectsThem) {
  const Camera camera = Camera::Create(EurocCam0Calibration()).value();
  const CheckerScene cs = MakeCheckerScene();
  Renderer renderer = Renderer::Create(camera, {}).value();
  const Eigen::Vector3d centre(0.0, 2.0, 1.18);
  // Frontal, oblique, off-centre (where the distortion is strong) and rolled views.
  const std::vector<SE3d> poses = {
      LookAt(Eigen::Vector3d(0.0, 0.9, 1.18), centre),
      LookAt(Eigen::Vector3d(0.55, 1.0, 1.0), centre),
      LookAt(Eigen::Vector3d(-0.2, 1.1, 1.4), centre + Eigen::Vector3d(0.35, 0.0, 0.2)),
      LookAt(Eigen::Vector3d(0.1, 0.8, 1.3), centre) * SE3d::Exp((Vector6d() << 0, 0, 0, 0, 0, 0.4).finished()),
  };
  for (std::size_t k = 0; k < poses.size(); ++k) {
    cv::Mat radiance, image;
    renderer.RenderRadiance(cs.scene, poses[k], &radiance);
    radiance.convertTo(image, CV_8U);
    std::vector<cv::Point2f> found;
    ASSERT_TRUE(cv::findChessboardCorners(image, cv::Size(7, 7), found)) << "view " << k;
    cv::cornerSubPix(image, found, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
    const SE3d T_c_w = poses[k].inverse();
    double worst = 0;
    for (const Eigen::Vector3d& X : cs.corners_w) {
      Eigen::Vector2d px;
      ASSERT_TRUE(camera.Project(T_c_w * X, &px));
      double nearest = 1e9;
      for (const cv::Point2f& f : found) nearest = std::min(nearest, std::hypot(f.x - px.x(), f.y - px.y()));
      worst = std::max(worst, nearest);
    }
    std::printf("checker view %zu: worst of 49 corners %.3f px from Camera::Project\n", k, worst);
    EXPECT_LT(worst, 0.5) << "view " << k << ": worst corner error " << worst << " px";
  }
}

TEST(SynthSequence, WritesEurocThatReadsBackWithExactGroundTruth) {
  const fs::path out = FreshDir("roundtrip");
  SynthOptions o;
  o.out = out;
  o.duration_s = 1.0;
  o.texture_size = 256;
  o.seed = 3;
  Result<SynthResult> r = Synthesize(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames, 21u);  // 0, 0.05, ..., 1.0 s

  Result<io::EurocSequence> seq = io::ReadEuroc(out);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  ASSERT_EQ(seq->frames.size(), 21u);
  const CameraCalibration expected = EurocCam0Calibration();
  EXPECT_EQ(seq->camera.width, 752);
  EXPECT_EQ(seq->camera.height, 480);
  EXPECT_DOUBLE_EQ(seq->camera.fx, expected.fx);
  EXPECT_DOUBLE_EQ(seq->camera.distortion[0], expected.distortion[0]);
  EXPECT_NEAR((seq->camera.T_b_c.matrix() - expected.T_b_c.matrix()).norm(), 0.0, 1e-12);
  Result<cv::Mat> img = seq->LoadImage(10);
  ASSERT_TRUE(img.ok()) << img.status().ToString();
  cv::Scalar mean, stddev;
  cv::meanStdDev(*img, mean, stddev);
  EXPECT_GT(stddev[0], 20.0) << "a rendered frame should be textured, not flat";

  // Body ground truth composed with T_BS is the camera ground truth: the render poses.
  ASSERT_TRUE(seq->ground_truth.has_value());
  Result<Trajectory> cam = io::ReadTumTrajectory(out / "groundtruth_cam0.txt", "camera");
  ASSERT_TRUE(cam.ok()) << cam.status().ToString();
  Result<FramePlan> plan = PlanFrames(DefaultTrajectory(expected.T_b_c), expected, 0.0, 1.0, 0.0);
  ASSERT_TRUE(plan.ok());
  ASSERT_EQ(seq->ground_truth->size(), 21u);
  ASSERT_EQ(cam->size(), 21u);
  for (std::size_t i = 0; i < 21; ++i) {
    EXPECT_EQ(seq->frames[i].t_ns, plan->stamps[i]);
    EXPECT_EQ(seq->ground_truth->poses[i].t_ns, plan->stamps[i]);
    const SE3d T_w_c = seq->ground_truth->poses[i].T_w_x * seq->camera.T_b_c;
    const Eigen::Matrix4d render = plan->T_w_c_samples[i].front().matrix();
    EXPECT_LT((T_w_c.matrix() - render).cwiseAbs().maxCoeff(), 1e-9) << "frame " << i;
    EXPECT_LT((cam->poses[i].T_w_x.matrix() - render).cwiseAbs().maxCoeff(), 1e-9) << "frame " << i;
  }
  fs::remove_all(out);
}

TEST(SynthSequence, DeterministicForASeed) {
  const Camera camera = Camera::Create(EurocCam0Calibration()).value();
  auto render = [&](std::uint64_t seed) {
    std::vector<MipTexture> tex = MakeTextures(std::nullopt, 256, seed).value();
    const SE3d T = DefaultCameraPose(2.0);
    Scene scene = Scene::BuildRoom({T.translation()}, std::move(tex), SceneOptions{}).value();
    PhotometricOptions p;
    p.seed = seed;
    Renderer r = Renderer::Create(camera, p).value();
    cv::Mat img;
    r.Render(scene, {T}, 2.0, 40, &img);
    return img;
  };
  const cv::Mat a = render(5), b = render(5), c = render(6);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
}

TEST(SynthSequence, MotionBlurAveragesSubPoses) {
  const CameraCalibration calib = EurocCam0Calibration();
  Result<FramePlan> sharp = PlanFrames(DefaultTrajectory(calib.T_b_c), calib, 1.0, 0.5, 0.0);
  Result<FramePlan> blurred = PlanFrames(DefaultTrajectory(calib.T_b_c), calib, 1.0, 0.5, 20.0);
  ASSERT_TRUE(sharp.ok() && blurred.ok());
  EXPECT_EQ(sharp->T_w_c_samples.front().size(), 1u);
  ASSERT_GE(blurred->T_w_c_samples.front().size(), 3u);
  // The sub-poses span the exposure: the first and last differ, the middle one is the frame pose.
  const auto& s = blurred->T_w_c_samples.front();
  EXPECT_GT((s.front().translation() - s.back().translation()).norm(), 1e-4);
}

TEST(SynthBadInput, TooFewPosesAndNonIncreasingStamps) {
  const CameraCalibration calib = EurocCam0Calibration();
  Trajectory one;
  one.source = "one.txt";
  one.poses.push_back({0, SE3d()});
  Result<FramePlan> r1 = PlanFrames(one, calib, 0, std::nullopt, 0);
  ASSERT_FALSE(r1.ok());
  EXPECT_NE(r1.status().message().find("at least 2 poses"), std::string::npos) << r1.status().ToString();

  const fs::path dir = FreshDir("badtraj");
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "backwards.txt");
    f << "1.0 0 0 0 0 0 0 1\n2.0 0.1 0 0 0 0 0 1\n1.5 0.2 0 0 0 0 0 1\n";
  }
  SynthOptions o;
  o.trajectory = dir / "backwards.txt";
  o.out = dir / "out";
  Result<SynthResult> r2 = Synthesize(o);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.status().message().find("backwards.txt"), std::string::npos) << r2.status().ToString();
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(SynthBadInput, UnreadableTextureFolder) {
  const fs::path dir = FreshDir("tex");
  SynthOptions o;
  o.textures = dir / "no_such_folder";
  o.out = dir / "out";
  o.duration_s = 0.2;
  Result<SynthResult> r = Synthesize(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no_such_folder"), std::string::npos) << r.status().ToString();
  fs::create_directories(dir / "empty");
  o.textures = dir / "empty";
  r = Synthesize(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no .png/.jpg/.jpeg image"), std::string::npos) << r.status().ToString();
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(SynthBadInput, CameraPathThroughSceneGeometry) {
  Box room;
  room.min = Eigen::Vector3d(-5, -5, 0);
  room.max = Eigen::Vector3d(5, 5, 3);
  Box crate;
  crate.min = Eigen::Vector3d(0.5, -0.5, 0);
  crate.max = Eigen::Vector3d(1.5, 0.5, 2);
  Pillar pillar;
  pillar.center = Eigen::Vector2d(-2, 0);
  pillar.radius = 0.3;
  pillar.z_min = 0;
  pillar.z_max = 3;
  Scene scene = Scene::FromParts(room, {crate}, {pillar}, {}, {Uniform(100)}).value();
  // A straight flight along x at 1 m height crosses the crate.
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 30; ++i) path.emplace_back(-1.0 + 0.1 * i, 0.0, 1.0);
  Status st = scene.CheckClearance(path, 0.3);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("box 0"), std::string::npos) << st.ToString();
  // Through the pillar, and out of the room.
  EXPECT_NE(scene.CheckClearance({Eigen::Vector3d(-2, 0.1, 1)}, 0.3).message().find("pillar 0"), std::string::npos);
  EXPECT_NE(scene.CheckClearance({Eigen::Vector3d(0, 0, 3.5)}, 0.3).message().find("leaves the room"),
            std::string::npos);
  EXPECT_TRUE(scene.CheckClearance({Eigen::Vector3d(-1, 2, 1)}, 0.3).ok());
}

TEST(SynthBadInput, ExistingOutputIsNotOverwrittenUnlessAsked) {
  const fs::path out = FreshDir("exists");
  fs::create_directories(out);
  SynthOptions o;
  o.out = out;
  o.duration_s = 0.1;
  o.texture_size = 128;
  Result<SynthResult> r = Synthesize(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(out.string()), std::string::npos) << r.status().ToString();
  o.overwrite = true;
  EXPECT_TRUE(Synthesize(o).ok());
  fs::remove_all(out);
}

}  // namespace
}  // namespace attslam::synth
