#include "runtime/io/settings.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/io/io_test_util.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::TempDir;
using testing::WriteText;

const fs::path kEurocSettings = fs::path(ATTSLAM_IO_TEST_DATA) / "EuRoC.yaml";

// The EuRoC.yaml of tests/io/data with `key: value` lines replaced or removed (empty replacement).
std::string EurocWith(std::string_view key, std::string_view line) {
  std::string text = testing::ReadText(kEurocSettings);
  const std::size_t at = text.find(std::string(key) + ":");
  EXPECT_NE(at, std::string::npos) << key;
  const std::size_t end = text.find('\n', at);
  text.replace(at, end - at, line);
  return text;
}

class OrbSlamSettings : public ::testing::Test {
 protected:
  Result<Settings> Read(std::string_view text, std::optional<ImageSize> size = std::nullopt) {
    WriteText(path_, text);
    return ReadOrbSlamSettings(path_, size);
  }
  std::string Error(std::string_view text, std::optional<ImageSize> size = std::nullopt) {
    return Read(text, size).status().message();
  }
  TempDir tmp_;
  fs::path path_ = tmp_ / "settings.yaml";
};

TEST_F(OrbSlamSettings, ReadsOrbSlam2EurocFile) {
  const Result<Settings> s = ReadOrbSlamSettings(kEurocSettings);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->path, kEurocSettings.string());
  const CameraCalibration& c = s->camera;
  EXPECT_EQ(c.model, CameraModelType::kPinholeRadtan);
  EXPECT_EQ(c.fx, 458.654);
  EXPECT_EQ(c.fy, 457.296);
  EXPECT_EQ(c.cx, 367.215);
  EXPECT_EQ(c.cy, 248.375);
  EXPECT_EQ(c.distortion, (std::array<double, 4>{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05}));
  EXPECT_EQ(c.width, 752);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.rate_hz, 20.0);
  EXPECT_TRUE(s->image_size_from_file);
  EXPECT_TRUE(s->rgb);
  EXPECT_EQ(s->orb.features, 1000);
  EXPECT_EQ(s->orb.scale_factor, 1.2);
  EXPECT_EQ(s->orb.levels, 8);
  EXPECT_EQ(s->orb.ini_fast, 20);
  EXPECT_EQ(s->orb.min_fast, 7);
  // A matching dataset size is accepted, a different one is an error naming both.
  EXPECT_TRUE(ReadOrbSlamSettings(kEurocSettings, ImageSize{752, 480}).ok());
  EXPECT_THAT(ReadOrbSlamSettings(kEurocSettings, ImageSize{640, 480}).status().message(),
              HasSubstr("EuRoC.yaml: Camera.width x Camera.height = 752x480 but the dataset's images are 640x480"));
}

TEST_F(OrbSlamSettings, MissingRequiredFieldsNameFileAndField) {
  for (const char* key : {"Camera.fx", "Camera.fy", "Camera.cx", "Camera.cy", "Camera.k1", "Camera.k2", "Camera.p1",
                          "Camera.p2", "ORBextractor.nFeatures", "ORBextractor.scaleFactor", "ORBextractor.nLevels",
                          "ORBextractor.iniThFAST", "ORBextractor.minThFAST"}) {
    const Result<Settings> s = Read(EurocWith(key, ""));
    ASSERT_FALSE(s.ok()) << key;
    EXPECT_EQ(s.status().code(), StatusCode::kParseError);
    EXPECT_THAT(s.status().message(), HasSubstr(path_.string() + ": missing field " + key)) << key;
  }
  EXPECT_THAT(Error(EurocWith("Camera.height", "")), HasSubstr("missing field Camera.height (the other one is given)"));
}

TEST_F(OrbSlamSettings, ImageSizeFromTheDataset) {
  const std::string text = EurocWith("Camera.height", "");
  const std::string no_size = text.substr(0, text.find("Camera.width")) + text.substr(text.find("# Frame rate"));
  EXPECT_THAT(Error(no_size), HasSubstr("missing fields Camera.width and Camera.height"));
  const Result<Settings> s = Read(no_size, ImageSize{752, 480});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_FALSE(s->image_size_from_file);
  EXPECT_EQ(s->camera.width, 752);
  EXPECT_EQ(s->camera.height, 480);
  // Optional fields: without fps and RGB the defaults hold.
  const Result<Settings> d = Read(EurocWith("Camera.fps", "") + "\n", std::nullopt);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->camera.rate_hz, 0.0);
}

TEST_F(OrbSlamSettings, BadValues) {
  EXPECT_THAT(Error(EurocWith("Camera.k1", "Camera.k1: \"strong\"")),
              HasSubstr(": Camera.k1: expected a number, found the string 'strong'"));
  EXPECT_THAT(Error(EurocWith("ORBextractor.nLevels", "ORBextractor.nLevels: 8.5")),
              HasSubstr("ORBextractor.nLevels: expected an integer, found 8.5"));
  EXPECT_THAT(Error(EurocWith("Camera.RGB", "Camera.RGB: 2")), HasSubstr("Camera.RGB: expected 0 (BGR) or 1 (RGB)"));
  EXPECT_THAT(Error(EurocWith("Camera.fx", "Camera.fx: -458.654")),
              HasSubstr(path_.string() + ": camera.fx: must be > 0"));
  EXPECT_THAT(Error(EurocWith("ORBextractor.minThFAST", "ORBextractor.minThFAST: 25")),
              HasSubstr(path_.string() + ": ORBextractor.minThFAST: must be < ORBextractor.iniThFAST"));
  EXPECT_THAT(
      Error(EurocWith("Camera.p2", "Camera.p2: 1.76187114e-05\nCamera.k3: 0.1")),
      HasSubstr("Camera.k3 = 0.1: the radial-tangential model here has k1 k2 p1 p2 only, so k3 must be 0 or absent"));
  EXPECT_TRUE(Read(EurocWith("Camera.p2", "Camera.p2: 1.76187114e-05\nCamera.k3: 0.0")).ok());
  EXPECT_THAT(Error(EurocWith("Camera.fx", "Camera.type: \"Fisheye\"\nCamera.fx: 458.654")),
              HasSubstr("Camera.type: expected \"PinHole\" or \"KannalaBrandt8\", found \"Fisheye\""));
  const Result<Settings> pinhole = Read(EurocWith("Camera.fx", "Camera.type: \"PinHole\"\nCamera.fx: 458.654"));
  ASSERT_TRUE(pinhole.ok()) << pinhole.status().ToString();
  EXPECT_EQ(pinhole->camera.model, CameraModelType::kPinholeRadtan);
}

// Entropy.* (Attention-SLAM's entropy keyframes): optional, each key on its own; bad values name file and key.
TEST_F(OrbSlamSettings, EntropyKeysAreOptionalAndValidated) {
  const Result<Settings> none = ReadOrbSlamSettings(kEurocSettings);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->entropy.mode.has_value());
  EXPECT_FALSE(none->entropy.threshold.has_value());

  const std::string base = testing::ReadText(kEurocSettings);
  Result<Settings> s = Read(base + "\nEntropy.mode: \"veto\"\nEntropy.threshold: 0.85\n");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->entropy.mode, EntropyMode::kVeto);
  EXPECT_EQ(s->entropy.threshold, 0.85);
  s = Read(base + "\nEntropy.mode: \"both\"\n");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->entropy.mode, EntropyMode::kBoth);
  EXPECT_FALSE(s->entropy.threshold.has_value());  // left to the command line or the default
  s = Read(base + "\nEntropy.threshold: 1\n");   // an integer is a number
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->entropy.threshold, 1.0);
  EXPECT_FALSE(s->entropy.mode.has_value());

  EXPECT_EQ(Error(base + "\nEntropy.mode: \"sometimes\"\n"),
            path_.string() + ": Entropy.mode: expected \"off\", \"veto\", \"trigger\" or \"both\", found \"sometimes\"");
  EXPECT_THAT(Error(base + "\nEntropy.mode: 1\n"), HasSubstr(": Entropy.mode: expected a string, found 1"));
  EXPECT_EQ(Error(base + "\nEntropy.threshold: -0.5\n"),
            path_.string() + ": Entropy.threshold: expected a finite number > 0 (the paper: 0.9), got -0.5");
  EXPECT_THAT(Error(base + "\nEntropy.threshold: \"high\"\n"),
              HasSubstr(": Entropy.threshold: expected a number, found the string 'high'"));
}

// Saliency.* (Attention-SLAM's weights): optional; the source stays text for the run to parse, the floor is checked.
TEST_F(OrbSlamSettings, SaliencyKeysAreOptionalAndTheFloorIsChecked) {
  const Result<Settings> none = ReadOrbSlamSettings(kEurocSettings);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->saliency.source.has_value());
  EXPECT_FALSE(none->saliency.floor.has_value());

  const std::string base = testing::ReadText(kEurocSettings);
  Result<Settings> s = Read(base + "\nSaliency.source: \"maps:/data/salient\"\nSaliency.floor: 32\n");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->saliency.source, "maps:/data/salient");
  EXPECT_EQ(s->saliency.floor, 32.0);
  s = Read(base + "\nSaliency.floor: 0\n");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->saliency.floor, 0.0);
  EXPECT_FALSE(s->saliency.source.has_value());

  EXPECT_EQ(Error(base + "\nSaliency.floor: 300\n"),
            path_.string() + ": Saliency.floor: expected a number in 0..255 (b in w = (p + b) / 255), found 300");
  EXPECT_EQ(Error(base + "\nSaliency.floor: -1\n"),
            path_.string() + ": Saliency.floor: expected a number in 0..255 (b in w = (p + b) / 255), found -1");
  EXPECT_THAT(Error(base + "\nSaliency.source: 3\n"), HasSubstr(": Saliency.source: expected a string, found 3"));
}

TEST_F(OrbSlamSettings, KannalaBrandt8) {
  const std::string text =
      "%YAML:1.0\nCamera.type: \"KannalaBrandt8\"\nCamera.fx: 190.97847715128717\nCamera.fy: 190.9733070521226\n"
      "Camera.cx: 254.93170605935475\nCamera.cy: 256.8974428996504\nCamera.k1: 0.0034823894022493434\n"
      "Camera.k2: 0.0007150348452162257\nCamera.k3: -0.0020532361418706202\nCamera.k4: 0.00020293673591811182\n"
      "Camera.width: 512\nCamera.height: 512\nCamera.fps: 20.0\nCamera.RGB: 1\nORBextractor.nFeatures: 1500\n"
      "ORBextractor.scaleFactor: 1.2\nORBextractor.nLevels: 8\nORBextractor.iniThFAST: 20\nORBextractor.minThFAST: 7\n";
  const Result<Settings> s = Read(text);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->camera.model, CameraModelType::kEquidistant);
  EXPECT_EQ(s->camera.distortion[2], -0.0020532361418706202);
  EXPECT_EQ(s->orb.features, 1500);
  std::string no_k4 = text;
  no_k4.erase(no_k4.find("Camera.k4"), no_k4.find("Camera.width") - no_k4.find("Camera.k4"));
  EXPECT_THAT(Error(no_k4), HasSubstr("missing field Camera.k4"));
}

TEST_F(OrbSlamSettings, UnreadableFiles) {
  EXPECT_EQ(ReadOrbSlamSettings(tmp_ / "absent.yaml").status().code(), StatusCode::kNotFound);
  const Result<Settings> broken = Read("%YAML:1.0\nCamera.fx: [1, 2\nCamera.fy: 3\n");
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.status().code(), StatusCode::kParseError);
  EXPECT_THAT(broken.status().message(), HasSubstr(path_.string() + ":3: "));
  EXPECT_THAT(broken.status().message(), HasSubstr("(OpenCV YAML parser)"));
}

// A crash of tests/fuzz/settings_fuzzer (minimised; in its corpus as opencv_length_error.yaml): OpenCV's parser
// throws std::length_error, not cv::Exception, on this file, and the reader let it out (std::terminate).
TEST_F(OrbSlamSettings, ParserExceptionsOtherThanOpenCvsAreParseErrors) {
  const Result<Settings> r = Read("%YAML:1.\n{ :");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kParseError);
  EXPECT_THAT(r.status().message(), HasSubstr(path_.string() + ": OpenCV cannot parse the file: "));
}

}  // namespace
}  // namespace attslam::io
