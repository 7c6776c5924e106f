// The entropy outputs of a run from hand-built frame results and keyframe records: which keyframe gets which
// covariance, the sidecar's exact text, the veto/trigger counts and beta.
#include "runtime/slam/entropy_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace attslam::slam {
namespace {

tracking::FrameResult Frame(std::int64_t index, bool keyframe, std::optional<double> log_det,
                            tracking::EntropyEffect effect = tracking::EntropyEffect::kNone) {
  tracking::FrameResult f;
  f.index = index;
  f.stamp = 1000 * index;
  f.tracked = log_det.has_value();
  f.keyframe = keyframe;
  if (log_det) {
    f.entropy.log_det_covariance = *log_det;
    f.entropy.h = 8.513631199228037 + 0.5 * *log_det;
  }
  f.entropy_effect = effect;
  return f;
}

mapping::KeyFrameRecord Record(map::KeyFrameId id, std::int64_t frame, bool culled = false) {
  mapping::KeyFrameRecord r;
  r.id = id;
  r.frame_index = frame;
  r.stamp = 1000 * frame;
  r.culled = culled;
  return r;
}

// Map 1: keyframe 0 from frame 3 (the origin: its frame was never tracked), keyframe 1 from frame 10 (the
// initialisation, ln|Sigma| = -80), keyframe 2 from frame 12 (-74, culled later). Frame 11 is tracked (-60) but
// no keyframe, so its covariance is in no row.
struct SmallRun {
  std::vector<tracking::FrameResult> frames{
      Frame(3, false, std::nullopt),
      Frame(10, true, -80.0),
      Frame(11, false, -60.0, tracking::EntropyEffect::kVetoed),
      Frame(12, true, -74.0, tracking::EntropyEffect::kTriggered),
      Frame(13, false, -70.0, tracking::EntropyEffect::kVetoed),
  };
  std::vector<mapping::KeyFrameRecord> keyframes{Record(2, 12, /*culled=*/true), Record(0, 3), Record(1, 10)};
};

TEST(EntropyReport, EachKeyFrameGetsTheCovarianceOfTheFrameItWasMadeFrom) {
  const SmallRun run;
  const std::vector<KeyFrameEntropy> rows = KeyFrameEntropies(run.frames, run.keyframes);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].id, 0);  // ordered by id
  EXPECT_EQ(rows[0].frame_index, 3);
  EXPECT_FALSE(rows[0].log_det_covariance.has_value());
  EXPECT_FALSE(rows[0].entropy_nats.has_value());
  EXPECT_EQ(rows[1].id, 1);
  EXPECT_EQ(*rows[1].log_det_covariance, -80.0);
  EXPECT_NEAR(*rows[1].entropy_nats, -31.486368801, 1e-9);
  EXPECT_EQ(rows[2].id, 2);
  EXPECT_EQ(rows[2].stamp, 12000);
  EXPECT_EQ(*rows[2].log_det_covariance, -74.0);

  EXPECT_EQ(KeyFrameEntropyCsv(rows),
            "keyframe_id,frame_index,timestamp_ns,log_det_covariance,entropy_nats\n"
            "0,3,3000,,\n"
            "1,10,10000,-80.000000,-31.486369\n"
            "2,12,12000,-74.000000,-28.486369\n");
}

TEST(EntropyReport, CountsAndBetaAsHalfTheMeanNegativeDecimalLogDeterminant) {
  const SmallRun run;
  EntropyKeyFrameOptions options;
  options.mode = EntropyMode::kBoth;
  options.threshold = 0.8;
  const EntropySummary s = SummarizeEntropy(options, run.frames, KeyFrameEntropies(run.frames, run.keyframes));
  EXPECT_EQ(s.options.mode, EntropyMode::kBoth);
  EXPECT_EQ(s.options.threshold, 0.8);
  EXPECT_EQ(s.vetoed, 2);
  EXPECT_EQ(s.triggered, 1);
  EXPECT_EQ(s.keyframes_with_covariance, 2);  // keyframe 0 has none
  // mean ln|Sigma| = (-80 - 74) / 2 = -77; beta = 0.5 * 77 / ln 10 = 16.720337553.
  EXPECT_DOUBLE_EQ(*s.beta_log_det_mean, -77.0);
  EXPECT_NEAR(*s.beta, 16.720337553, 1e-9);
}

TEST(EntropyReport, NoKeyFrameWithACovarianceGivesNoBeta) {
  const std::vector<tracking::FrameResult> frames{Frame(0, false, std::nullopt), Frame(1, false, std::nullopt)};
  const std::vector<KeyFrameEntropy> rows = KeyFrameEntropies(frames, {Record(0, 0)});
  const EntropySummary s = SummarizeEntropy(EntropyKeyFrameOptions{}, frames, rows);
  EXPECT_EQ(s.keyframes_with_covariance, 0);
  EXPECT_FALSE(s.beta.has_value());
  EXPECT_FALSE(s.beta_log_det_mean.has_value());
  EXPECT_EQ(KeyFrameEntropyCsv({}), "keyframe_id,frame_index,timestamp_ns,log_det_covariance,entropy_nats\n");
  EXPECT_EQ(OptionalField(std::nullopt), "");
  EXPECT_EQ(OptionalField(0.9047206739), "0.904721");
}

}  // namespace
}  // namespace attslam::slam
