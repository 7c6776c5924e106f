// The centre-bias baseline scored against real human fixations (../shared/data/saliency). The MIT benchmark's
// centre baseline scores CC ~0.38, NSS ~0.92, KL ~1.24, SIM ~0.45, AUC-Judd ~0.78 on MIT300; a correct metric
// implementation puts the mean over a few images of another free-viewing dataset in the same neighbourhood.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "runtime/eval/saliency_metrics.h"
#include "runtime/saliency/center_bias.h"
#include "tests/support/test_data.h"

namespace attslam::eval {
namespace {

TEST(SaliencyMetricsData, CenterBiasOnScene500IsInTheBenchmarkRange) {
  ATTSLAM_REQUIRE_SHARED_DATA(root, "saliency/scene500");
  // The first eight 256x256 images of manifest.csv, plus 003 (1600x1200) for a large map.
  const std::vector<std::string> ids = {"001", "002", "003", "004", "005", "006", "007", "008", "010"};
  SaliencyScores mean;
  for (const std::string& id : ids) {
    const cv::Mat density = cv::imread((root / "density" / (id + ".png")).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat fixations = cv::imread((root / "fixations" / (id + ".png")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(density.empty()) << id;
    ASSERT_FALSE(fixations.empty()) << id;
    auto r = ScoreSaliency(saliency::CenterBiasMap(density.size()), density, fixations);
    ASSERT_TRUE(r.ok()) << id << ": " << r.status().ToString();
    std::printf("scene500/%s %dx%d  CC %.3f  NSS %.3f  KL %.3f  SIM %.3f  AUC-Judd %.3f\n", id.c_str(), density.cols,
                density.rows, r->cc, r->nss, r->kl, r->sim, r->auc_judd);
    // Per image: a centre prior beats chance on every metric but is far from a perfect predictor.
    EXPECT_GT(r->auc_judd, 0.55) << id;
    EXPECT_LT(r->auc_judd, 0.95) << id;
    EXPECT_GT(r->cc, 0.0) << id;
    EXPECT_LT(r->cc, 0.9) << id;
    mean.cc += r->cc / ids.size();
    mean.nss += r->nss / ids.size();
    mean.kl += r->kl / ids.size();
    mean.sim += r->sim / ids.size();
    mean.auc_judd += r->auc_judd / ids.size();
  }
  std::printf("scene500 mean of %zu  CC %.3f  NSS %.3f  KL %.3f  SIM %.3f  AUC-Judd %.3f\n", ids.size(), mean.cc,
              mean.nss, mean.kl, mean.sim, mean.auc_judd);
  EXPECT_GT(mean.cc, 0.25);
  EXPECT_LT(mean.cc, 0.6);
  EXPECT_GT(mean.nss, 0.6);
  EXPECT_LT(mean.nss, 1.6);
  EXPECT_GT(mean.kl, 0.8);
  EXPECT_LT(mean.kl, 2.5);
  EXPECT_GT(mean.sim, 0.2);
  EXPECT_LT(mean.sim, 0.55);
  EXPECT_GT(mean.auc_judd, 0.72);
  EXPECT_LT(mean.auc_judd, 0.88);
}

TEST(SaliencyMetricsData, CenterBiasOnMit1003DensityMaps) {
  ATTSLAM_REQUIRE_SHARED_DATA(root, "saliency/mit1003_60/fixation_maps");
  // Density maps only (no fixation points): the distribution metrics.
  const std::vector<std::string> names = {"i05june05_static_street_boston_p1010764", "i1007068829", "i1011319098",
                                          "i1021218710", "i104879632"};
  double cc = 0, kl = 0, sim = 0;
  for (const std::string& name : names) {
    const cv::Mat density = cv::imread((root / (name + ".jpg")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(density.empty()) << name;
    const cv::Mat center = saliency::CenterBiasMap(density.size());
    auto c = CorrelationCoefficient(center, density);
    auto k = KlDivergence(center, density);
    auto s = Similarity(center, density);
    ASSERT_TRUE(c.ok() && k.ok() && s.ok()) << name;
    std::printf("mit1003/%s %dx%d  CC %.3f  KL %.3f  SIM %.3f\n", name.c_str(), density.cols, density.rows, *c, *k, *s);
    cc += *c / names.size();
    kl += *k / names.size();
    sim += *s / names.size();
  }
  std::printf("mit1003 mean of %zu  CC %.3f  KL %.3f  SIM %.3f\n", names.size(), cc, kl, sim);
  EXPECT_GT(cc, 0.2);
  EXPECT_LT(cc, 0.7);
  EXPECT_GT(kl, 0.5);
  EXPECT_LT(kl, 2.5);
  EXPECT_GT(sim, 0.2);
  EXPECT_LT(sim, 0.65);
}

}  // namespace
}  // namespace attslam::eval
