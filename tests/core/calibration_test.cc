#include "runtime/core/calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace attslam {
namespace {

CameraCalibration Good() {
  CameraCalibration c;
  c.width = 752;
  c.height = 480;
  c.fx = 458.654;
  c.fy = 457.296;
  c.cx = 367.215;
  c.cy = 248.375;
  c.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  c.rate_hz = 20;
  return c;
}

TEST(CameraCalibration, ModelNames) {
  EXPECT_EQ(CameraModelName(CameraModelType::kPinholeRadtan), "pinhole-radtan");
  EXPECT_EQ(CameraModelName(CameraModelType::kEquidistant), "equidistant");
}

TEST(CameraCalibration, GoodIsValid) {
  EXPECT_TRUE(Good().Validate().ok()) << Good().Validate().ToString();
  CameraCalibration c = Good();
  c.rate_hz = 0;  // unknown rate
  c.cx = 0;
  c.cy = 480;
  EXPECT_TRUE(c.Validate().ok()) << c.Validate().ToString();
}

struct BadCase {
  std::function<void(CameraCalibration&)> mutate;
  std::string message;
};

TEST(CameraCalibration, EachBadFieldIsNamed) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<BadCase> cases = {
      {[](CameraCalibration& c) { c.width = 0; }, "camera.width: must be > 0, got 0"},
      {[](CameraCalibration& c) { c.height = -3; }, "camera.height: must be > 0, got -3"},
      {[](CameraCalibration& c) { c.fx = -1; }, "camera.fx: must be > 0 and finite, got -1"},
      {[inf](CameraCalibration& c) { c.fx = inf; }, "camera.fx: must be > 0 and finite, got inf"},
      {[](CameraCalibration& c) { c.fy = 0; }, "camera.fy: must be > 0 and finite, got 0"},
      {[](CameraCalibration& c) { c.fy = std::nan(""); }, "camera.fy: must be > 0 and finite, got nan"},
      {[](CameraCalibration& c) { c.cx = 800.5; }, "camera.cx: must be in [0, width = 752], got 800.5"},
      {[](CameraCalibration& c) { c.cx = -1; }, "camera.cx: must be in [0, width = 752], got -1"},
      {[](CameraCalibration& c) { c.cy = 481; }, "camera.cy: must be in [0, height = 480], got 481"},
      {[](CameraCalibration& c) { c.distortion[0] = std::nan(""); },
       "camera.k1: must be finite (distortion[0]), got nan"},
      {[inf](CameraCalibration& c) { c.distortion[3] = -inf; }, "camera.p2: must be finite (distortion[3]), got -inf"},
      {[](CameraCalibration& c) {
         c.model = CameraModelType::kEquidistant;
         c.distortion[2] = std::nan("");
       },
       "camera.k3: must be finite (distortion[2]), got nan"},
      {[](CameraCalibration& c) { c.rate_hz = -20; }, "camera.rate_hz: must be >= 0 and finite, got -20"},
      {[](CameraCalibration& c) { c.T_b_c.translation().x() = std::nan(""); }, "camera.T_b_c: must be finite"},
  };
  for (const BadCase& bad : cases) {
    CameraCalibration c = Good();
    bad.mutate(c);
    const Status st = c.Validate();
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << bad.message;
    EXPECT_EQ(st.message(), bad.message);
  }
}

}  // namespace
}  // namespace attslam
