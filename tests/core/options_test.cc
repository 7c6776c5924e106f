#include "runtime/core/options.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>
#include <utility>

namespace attslam {
namespace {

TEST(OrbOptions, DefaultsAreValid) {
  const OrbOptions o;
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().ToString();
  // The extremes of each range are accepted.
  OrbOptions edge;
  edge.features = 1;
  edge.scale_factor = 4.0;
  edge.levels = 16;
  edge.ini_fast = 255;
  edge.min_fast = 254;
  EXPECT_TRUE(edge.Validate().ok()) << edge.Validate().ToString();
  edge.levels = 1;
  edge.scale_factor = 1.0000001;
  edge.ini_fast = 2;
  edge.min_fast = 1;
  EXPECT_TRUE(edge.Validate().ok()) << edge.Validate().ToString();
}

struct BadCase {
  std::function<void(OrbOptions&)> mutate;
  std::string message;
};

TEST(OrbOptions, EachBadFieldIsNamed) {
  const std::vector<BadCase> cases = {
      {[](OrbOptions& o) { o.features = 0; }, "ORBextractor.nFeatures: must be > 0, got 0"},
      {[](OrbOptions& o) { o.features = -5; }, "ORBextractor.nFeatures: must be > 0, got -5"},
      {[](OrbOptions& o) { o.scale_factor = 0.9; }, "ORBextractor.scaleFactor: must be > 1, got 0.9"},
      {[](OrbOptions& o) { o.scale_factor = 1.0; }, "ORBextractor.scaleFactor: must be > 1, got 1"},
      {[](OrbOptions& o) { o.scale_factor = 4.5; }, "ORBextractor.scaleFactor: must be <= 4, got 4.5"},
      {[](OrbOptions& o) { o.scale_factor = std::nan(""); }, "ORBextractor.scaleFactor: must be > 1, got nan"},
      {[](OrbOptions& o) { o.levels = 0; }, "ORBextractor.nLevels: must be in [1, 16], got 0"},
      {[](OrbOptions& o) { o.levels = 17; }, "ORBextractor.nLevels: must be in [1, 16], got 17"},
      {[](OrbOptions& o) { o.ini_fast = 256; }, "ORBextractor.iniThFAST: must be in [1, 255], got 256"},
      {[](OrbOptions& o) { o.ini_fast = 0; }, "ORBextractor.iniThFAST: must be in [1, 255], got 0"},
      {[](OrbOptions& o) { o.min_fast = 0; }, "ORBextractor.minThFAST: must be > 0, got 0"},
      {[](OrbOptions& o) { o.min_fast = 20; }, "ORBextractor.minThFAST: must be < ORBextractor.iniThFAST (20), got 20"},
      {[](OrbOptions& o) { o.min_fast = 30; }, "ORBextractor.minThFAST: must be < ORBextractor.iniThFAST (20), got 30"},
  };
  for (const BadCase& c : cases) {
    OrbOptions o;
    c.mutate(o);
    const Status st = o.Validate();
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_EQ(st.message(), c.message);
  }
}

TEST(EntropyKeyFrameOptions, ModesByNameAndThresholdValidation) {
  for (const auto& [name, mode] : {std::pair{"off", EntropyMode::kOff}, std::pair{"veto", EntropyMode::kVeto},
                                   std::pair{"trigger", EntropyMode::kTrigger}, std::pair{"both", EntropyMode::kBoth}}) {
    EXPECT_EQ(ParseEntropyMode(name), mode) << name;
    EXPECT_EQ(EntropyModeName(mode), name);
  }
  for (const char* bad : {"", "Veto", "on", "veto ", "none"}) EXPECT_FALSE(ParseEntropyMode(bad).has_value()) << bad;

  EntropyKeyFrameOptions o;
  EXPECT_EQ(o.mode, EntropyMode::kOff);  // the baseline unless asked
  EXPECT_EQ(o.threshold, 0.9);           // the paper's
  EXPECT_TRUE(o.Validate().ok());
  EXPECT_FALSE(o.vetoes());
  EXPECT_FALSE(o.triggers());
  o.mode = EntropyMode::kVeto;
  EXPECT_TRUE(o.vetoes() && !o.triggers());
  o.mode = EntropyMode::kTrigger;
  EXPECT_TRUE(!o.vetoes() && o.triggers());
  o.mode = EntropyMode::kBoth;
  EXPECT_TRUE(o.vetoes() && o.triggers());
  o.threshold = 1e-9;
  EXPECT_TRUE(o.Validate().ok());
  o.threshold = 3.0;
  EXPECT_TRUE(o.Validate().ok());
  for (const auto& [t, text] : {std::pair{0.0, "0"}, std::pair{-0.9, "-0.9"},
                                std::pair{std::numeric_limits<double>::quiet_NaN(), "nan"},
                                std::pair{std::numeric_limits<double>::infinity(), "inf"}}) {
    o.threshold = t;
    const Status s = o.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(s.message(), std::string("Entropy.threshold: expected a finite number > 0 (the paper: 0.9), got ") + text);
  }
}

TEST(EntropySettings, ApplyToOverwritesOnlyWhatIsSet) {
  EntropyKeyFrameOptions o;
  o.mode = EntropyMode::kTrigger;
  o.threshold = 0.8;
  EntropySettings{}.ApplyTo(&o);
  EXPECT_EQ(o.mode, EntropyMode::kTrigger);
  EXPECT_EQ(o.threshold, 0.8);
  EntropySettings file;
  file.mode = EntropyMode::kVeto;
  file.ApplyTo(&o);
  EXPECT_EQ(o.mode, EntropyMode::kVeto);
  EXPECT_EQ(o.threshold, 0.8);
  EntropySettings cli;
  cli.threshold = 0.95;
  cli.ApplyTo(&o);
  EXPECT_EQ(o.mode, EntropyMode::kVeto);
  EXPECT_EQ(o.threshold, 0.95);
}

}  // namespace
}  // namespace attslam
