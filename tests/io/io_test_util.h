// Fixtures for the runtime/io tests: a unique temporary folder removed at the end of the test, and small
// EuRoC / TUM sequences built in it.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace attslam::io::testing {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("attslam_io_" + std::string(info ? info->name() : "test") + "_" +
                                         std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const fs::path& p) const { return path_ / p; }

 private:
  fs::path path_;
};

inline void WriteText(const fs::path& path, std::string_view text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

inline std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// A deterministic 8-bit test image (gradient plus pattern), so that round trips compare real content.
inline cv::Mat TestImage(int width, int height, int seed) {
  cv::Mat image(height, width, CV_8UC1);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c)
      image.at<unsigned char>(r, c) = static_cast<unsigned char>((r * 7 + c * 3 + seed * 31) ^ (r * c));
  }
  return image;
}

// The EuRoC cam0 sensor.yaml as the dataset ships it (without the %YAML directive of the Kimera copy).
inline constexpr std::string_view kEurocSensorYaml = R"(# General sensor definitions.
sensor_type: camera
comment: VI-Sensor cam0 (MT9M034)

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
         0.0, 0.0, 0.0, 1.0]

# Camera specific definitions.
rate_hz: 20
resolution: [752, 480]
camera_model: pinhole
intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
)";

// A EuRoC sequence of `n` synthetic 752x480 frames at 20 Hz from t0, with a matching ground truth, in root/mav0.
inline void MakeSyntheticEuroc(const fs::path& root, int n, long long t0 = 1403715273262142976LL) {
  const fs::path cam0 = root / "mav0" / "cam0";
  fs::create_directories(cam0 / "data");
  WriteText(cam0 / "sensor.yaml", kEurocSensorYaml);
  std::string csv = "#timestamp [ns],filename\n";
  std::string gt =
      "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z [],"
      "v_RS_R_x,v_RS_R_y,v_RS_R_z,b_w_x,b_w_y,b_w_z,b_a_x,b_a_y,b_a_z\n";
  for (int i = 0; i < n; ++i) {
    const long long t = t0 + 50000000LL * i;
    const std::string name = std::to_string(t) + ".png";
    ASSERT_TRUE(cv::imwrite((cam0 / "data" / name).string(), TestImage(752, 480, i)));
    csv += std::to_string(t) + "," + name + "\r\n";  // EuRoC's files have CRLF line ends
    gt += std::to_string(t) + "," + std::to_string(0.1 * i) + ",2,3,1,0,0,0,0,0,0,0,0,0,0,0,0\n";
  }
  WriteText(cam0 / "data.csv", csv);
  WriteText(root / "mav0" / "state_groundtruth_estimate0" / "data.csv", gt);
}

}  // namespace attslam::io::testing
