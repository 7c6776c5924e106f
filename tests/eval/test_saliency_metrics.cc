#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "runtime/eval/saliency_metrics.h"
#include "runtime/saliency/center_bias.h"

namespace attslam::eval {
namespace {

// A smooth, non-symmetric map with distinct values: two Gaussian blobs plus a ramp.
cv::Mat Blobs(cv::Size size) {
  cv::Mat m(size, CV_32F);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const double a = std::exp(-((x - 10.0) * (x - 10.0) + (y - 8.0) * (y - 8.0)) / 30.0);
      const double b = 0.5 * std::exp(-((x - 25.0) * (x - 25.0) + (y - 20.0) * (y - 20.0)) / 80.0);
      m.at<float>(y, x) = static_cast<float>(a + b + 0.001 * (x + size.width * y) / size.area());
    }
  }
  return m;
}

cv::Mat Row(std::vector<float> v) {
  return cv::Mat(1, static_cast<int>(v.size()), CV_32F, v.data()).clone();
}

TEST(SaliencyMetrics, IdenticalMapsAreAPerfectMatch) {
  const cv::Mat s = Blobs({32, 24});
  EXPECT_NEAR(*CorrelationCoefficient(s, s), 1.0, 1e-12);
  EXPECT_NEAR(*Similarity(s, s), 1.0, 1e-12);
  EXPECT_NEAR(*KlDivergence(s, s), 0.0, 1e-12);
}

TEST(SaliencyMetrics, NegatedMapHasCorrelationMinusOne) {
  const cv::Mat s = Blobs({32, 24});
  const cv::Mat neg = 2.0 - s;
  EXPECT_NEAR(*CorrelationCoefficient(neg, s), -1.0, 1e-12);
}

TEST(SaliencyMetrics, CorrelationMatchesHandComputation) {
  // a = (1, 2, 3, 4), b = (1, 3, 2, 6): means 2.5, 3; sum da db = 1.5*2 + 0.5*0 + 0.5*(-1) + 1.5*3 = 7;
  // sum da^2 = 5, sum db^2 = 4 + 0 + 1 + 9 = 14  =>  r = 7 / sqrt(70).
  EXPECT_NEAR(*CorrelationCoefficient(Row({1, 2, 3, 4}), Row({1, 3, 2, 6})), 7.0 / std::sqrt(70.0), 1e-12);
}

TEST(SaliencyMetrics, KlMatchesClosedFormOnTwoPixels) {
  // s = (1/4, 3/4), g = (3/4, 1/4): KL(g || s) = 3/4 log 3 + 1/4 log(1/3) = 1/2 log 3.
  EXPECT_NEAR(*KlDivergence(Row({1, 3}), Row({3, 1})), 0.5 * std::log(3.0), 1e-12);
  // A zero of the saliency where the density has mass: g log(eps + g / eps), the benchmark's finite penalty.
  const double eps = 2.220446049250313e-16;
  EXPECT_NEAR(*KlDivergence(Row({0, 1}), Row({1, 1})),
              0.5 * std::log(eps + 0.5 / eps) + 0.5 * std::log(eps + 0.5 / (1 + eps)), 1e-9);
}

TEST(SaliencyMetrics, SimilarityMatchesHandComputation) {
  // (0, 1, 2) -> range (0, 1/2, 1) -> (0, 1/3, 2/3); (2, 1, 0) -> (2/3, 1/3, 0); sum min = 1/3.
  EXPECT_NEAR(*Similarity(Row({0, 1, 2}), Row({2, 1, 0})), 1.0 / 3.0, 1e-12);
  // The range step removes offsets: (10, 11, 12) is the same distribution as (0, 1, 2).
  EXPECT_NEAR(*Similarity(Row({10, 11, 12}), Row({0, 1, 2})), 1.0, 1e-12);
}

TEST(SaliencyMetrics, NssOfAFixationOnTheMaximumIsItsZScore) {
  // (1, 2, 3, 6): mean 3, sample variance (4 + 1 + 0 + 9) / 3 = 14 / 3; pixel 4 is fixated: z = 3 / sqrt(14/3).
  const cv::Mat s = Row({1, 2, 3, 6});
  const cv::Mat f = Row({0, 0, 0, 1});
  EXPECT_NEAR(*NormalizedScanpathSaliency(s, f), 3.0 / std::sqrt(14.0 / 3.0), 1e-12);
  // Two fixations: mean of their z-scores, (-2 + 3) / 2 / sqrt(14/3).
  EXPECT_NEAR(*NormalizedScanpathSaliency(s, Row({1, 0, 0, 255})), 0.5 / std::sqrt(14.0 / 3.0), 1e-12);
}

TEST(SaliencyMetrics, AucJuddMatchesHandComputation) {
  // Saliency (4, 3, 2, 1), fixation on the 3: above its threshold are the 4 (non-fixated) and itself,
  // so the curve is (0,0), (1/3, 1), (1,1): area 1/3 * 1/2 + 2/3 = 5/6.
  EXPECT_NEAR(*AucJudd(Row({4, 3, 2, 1}), Row({0, 1, 0, 0})), 5.0 / 6.0, 1e-12);
  // Fixation on the maximum: (0,0), (0,1), (1,1) = 1.
  EXPECT_NEAR(*AucJudd(Row({4, 3, 2, 1}), Row({1, 0, 0, 0})), 1.0, 1e-12);
  // On the minimum: (0,0), (1,1) via (1,1): 1/2.
  EXPECT_NEAR(*AucJudd(Row({4, 3, 2, 1}), Row({0, 0, 0, 1})), 0.5, 1e-12);
}

TEST(SaliencyMetrics, FixationOnTheMaximumOfAnImage) {
  const cv::Mat s = Blobs({40, 30});
  cv::Point max_loc;
  cv::minMaxLoc(s, nullptr, nullptr, nullptr, &max_loc);
  cv::Mat f = cv::Mat::zeros(s.size(), CV_8U);
  f.at<uchar>(max_loc) = 1;
  EXPECT_NEAR(*AucJudd(s, f), 1.0, 1e-12);
  cv::Scalar mean, stddev;
  cv::meanStdDev(s, mean, stddev);  // population std; NSS uses the sample std
  const double n = static_cast<double>(s.total());
  const double z = (static_cast<double>(s.at<float>(max_loc)) - mean[0]) / (stddev[0] * std::sqrt(n / (n - 1)));
  EXPECT_NEAR(*NormalizedScanpathSaliency(s, f), z, 1e-6);
}

TEST(SaliencyMetrics, RandomMapScoresChance) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  cv::Mat s(200, 200, CV_32F);
  for (auto it = s.begin<float>(); it != s.end<float>(); ++it) *it = u(rng);
  cv::Mat f = cv::Mat::zeros(s.size(), CV_8U);
  std::uniform_int_distribution<int> px(0, 199);
  for (int i = 0; i < 2000; ++i) f.at<uchar>(px(rng), px(rng)) = 255;
  EXPECT_NEAR(*AucJudd(s, f), 0.5, 0.02);
  EXPECT_NEAR(*NormalizedScanpathSaliency(s, f), 0.0, 0.08);  // ~1 / sqrt(2000) std
  EXPECT_NEAR(*CorrelationCoefficient(s, Blobs(s.size())), 0.0, 0.02);
}

// AUC_Judd.m literally, for maps without ties: thresholds at the sorted fixated values,
// tp(i+1) = i / Nf, fp(i+1) = (sum(S >= thresh) - i) / (Npix - Nf), trapz with (0,0) and (1,1).
double AucJuddBruteForce(const cv::Mat& s, const cv::Mat& f) {
  std::vector<double> all, th;
  for (int y = 0; y < s.rows; ++y) {
    for (int x = 0; x < s.cols; ++x) {
      all.push_back(s.at<float>(y, x));
      if (f.at<uchar>(y, x) != 0) th.push_back(s.at<float>(y, x));
    }
  }
  std::sort(th.rbegin(), th.rend());
  const double nf = static_cast<double>(th.size()), np = static_cast<double>(all.size());
  std::vector<double> tp = {0}, fp = {0};
  for (std::size_t i = 0; i < th.size(); ++i) {
    const double above =
        static_cast<double>(std::count_if(all.begin(), all.end(), [&](double v) { return v >= th[i]; }));
    tp.push_back(static_cast<double>(i + 1) / nf);
    fp.push_back((above - static_cast<double>(i + 1)) / (np - nf));
  }
  tp.push_back(1);
  fp.push_back(1);
  double area = 0;
  for (std::size_t i = 1; i < tp.size(); ++i) area += (fp[i] - fp[i - 1]) * (tp[i] + tp[i - 1]) / 2;
  return area;
}

TEST(SaliencyMetrics, AucJuddMatchesTheMitAlgorithm) {
  const cv::Mat s = Blobs({40, 30});  // distinct values: no ties, so no jitter is needed
  cv::Mat f = cv::Mat::zeros(s.size(), CV_8U);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> col(0, 39), row(0, 29);
  for (int i = 0; i < 60; ++i) f.at<uchar>(row(rng), col(rng)) = 1;
  const double auc = *AucJudd(s, f);
  EXPECT_NEAR(auc, AucJuddBruteForce(s, f), 1e-12);
  EXPECT_GT(auc, 0.5);
}

TEST(SaliencyMetrics, AucJuddTiesAreDeterministicAndSplitEvenly) {
  // Saliency 1 on the left half, 0 on the right; all fixations on the left. Within the tied left half fixations
  // and non-fixated pixels interleave at random, so the curve runs straight from (0,0) to (1/2, 1): AUC ~ 3/4.
  cv::Mat s = cv::Mat::zeros(100, 100, CV_8U);
  s(cv::Rect(0, 0, 50, 100)).setTo(1);
  cv::Mat f = cv::Mat::zeros(s.size(), CV_8U);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> col(0, 49), row(0, 99);
  for (int i = 0; i < 500; ++i) f.at<uchar>(row(rng), col(rng)) = 1;
  const double auc = *AucJudd(s, f);
  EXPECT_NEAR(auc, 0.75, 0.02);
  EXPECT_EQ(*AucJudd(s, f), auc);
}

TEST(SaliencyMetrics, Invariances) {
  const cv::Mat s = Blobs({32, 24});
  const cv::Mat g = saliency::CenterBiasMap(s.size());
  cv::Mat f = cv::Mat::zeros(s.size(), CV_8U);
  for (int i = 0; i < 20; ++i) f.at<uchar>((7 * i) % 24, (11 * i + 3) % 32) = 1;
  const cv::Mat affine = 3.5 * s + 2.0;
  const cv::Mat scaled = 40.0 * s;
  EXPECT_NEAR(*CorrelationCoefficient(affine, g), *CorrelationCoefficient(s, g), 1e-6);
  EXPECT_NEAR(*NormalizedScanpathSaliency(affine, f), *NormalizedScanpathSaliency(s, f), 1e-5);
  EXPECT_NEAR(*KlDivergence(scaled, g), *KlDivergence(s, g), 1e-6);
  EXPECT_NEAR(*KlDivergence(s, 0.25 * g), *KlDivergence(s, g), 1e-6);
  EXPECT_NEAR(*Similarity(scaled, g), *Similarity(s, g), 1e-6);
  EXPECT_NEAR(*AucJudd(affine, f), *AucJudd(s, f), 1e-12);
  // KL is not offset-invariant: an offset flattens the distribution.
  EXPECT_GT(std::abs(*KlDivergence(affine, g) - *KlDivergence(s, g)), 1e-3);
}

TEST(SaliencyMetrics, EightBitAndFloatMapsAgree) {
  cv::Mat s8 = cv::Mat::zeros(10, 10, CV_8U);
  for (int i = 0; i < 100; ++i) s8.at<uchar>(i / 10, i % 10) = static_cast<uchar>((i * 37) % 256);
  cv::Mat s32;
  s8.convertTo(s32, CV_32F, 1.0 / 255);
  const cv::Mat g = saliency::CenterBiasMap(s8.size());
  EXPECT_NEAR(*CorrelationCoefficient(s8, g), *CorrelationCoefficient(s32, g), 1e-6);  // s32 is float-rounded
  EXPECT_NEAR(*Similarity(s8, g), *Similarity(s32, g), 1e-6);
}

TEST(SaliencyMetrics, ScoreSaliencyComputesAllFive) {
  const cv::Mat s = Blobs({32, 24});
  const cv::Mat g = saliency::CenterBiasMap(s.size(), 0.2);
  cv::Mat f = cv::Mat::zeros(s.size(), CV_8U);
  f.at<uchar>(8, 10) = 1;
  f.at<uchar>(12, 16) = 1;
  auto r = ScoreSaliency(s, g, f);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->cc, *CorrelationCoefficient(s, g));
  EXPECT_EQ(r->nss, *NormalizedScanpathSaliency(s, f));
  EXPECT_EQ(r->kl, *KlDivergence(s, g));
  EXPECT_EQ(r->sim, *Similarity(s, g));
  EXPECT_EQ(r->auc_judd, *AucJudd(s, f));
  auto bad = ScoreSaliency(s, g, cv::Mat::zeros(s.size(), CV_8U));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("NSS"), std::string::npos) << bad.status().message();
}

TEST(SaliencyMetrics, CenterBiasMapShape) {
  const cv::Mat c = saliency::CenterBiasMap({101, 51}, 0.2);
  ASSERT_EQ(c.type(), CV_32F);
  ASSERT_EQ(c.size(), cv::Size(101, 51));
  EXPECT_FLOAT_EQ(c.at<float>(25, 50), 1.0f);
  // sigma = 0.2 * min(101, 51) = 10.2 px, isotropic: one sigma along either axis gives exp(-1/2).
  EXPECT_NEAR(c.at<float>(25, 50 + 10), std::exp(-100.0 / (2 * 10.2 * 10.2)), 1e-6);
  EXPECT_NEAR(c.at<float>(25 + 10, 50), std::exp(-100.0 / (2 * 10.2 * 10.2)), 1e-6);
  EXPECT_FLOAT_EQ(c.at<float>(0, 0), c.at<float>(50, 100));  // symmetric
}

TEST(SaliencyMetrics, SizeMismatchNamesBothSizes) {
  const cv::Mat a = Blobs({32, 24}), b = Blobs({16, 24});
  auto r = CorrelationCoefficient(a, b);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("32x24"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("16x24"), std::string::npos) << r.status().message();
  EXPECT_FALSE(NormalizedScanpathSaliency(a, b).ok());
  EXPECT_FALSE(KlDivergence(a, b).ok());
  EXPECT_FALSE(Similarity(a, b).ok());
  EXPECT_FALSE(AucJudd(a, b).ok());
}

TEST(SaliencyMetrics, BadInputsAreErrors) {
  const cv::Mat s = Blobs({8, 8});
  const cv::Mat constant(8, 8, CV_32F, cv::Scalar(0.5));
  cv::Mat f = cv::Mat::zeros(8, 8, CV_8U);
  f.at<uchar>(2, 3) = 1;
  const cv::Mat none = cv::Mat::zeros(8, 8, CV_8U);
  const cv::Mat all = cv::Mat::ones(8, 8, CV_8U);

  const auto expect_error = [](const Result<double>& r, const char* needle) {
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
  };
  expect_error(CorrelationCoefficient(cv::Mat(), s), "empty");
  expect_error(CorrelationCoefficient(constant, s), "constant");
  expect_error(CorrelationCoefficient(s, constant), "density map is constant");
  expect_error(NormalizedScanpathSaliency(constant, f), "constant");
  expect_error(NormalizedScanpathSaliency(s, none), "no fixated");
  expect_error(AucJudd(constant, f), "constant");
  expect_error(AucJudd(s, none), "no fixated");
  expect_error(AucJudd(s, all), "every pixel");
  expect_error(Similarity(constant, s), "constant");
  expect_error(KlDivergence(cv::Mat::zeros(8, 8, CV_32F), s), "all zero");
  expect_error(KlDivergence(s - 0.5, s), "negative");
  expect_error(CorrelationCoefficient(cv::Mat(8, 8, CV_32FC3, cv::Scalar::all(1)), s), "single-channel");
  cv::Mat with_nan = s.clone();
  with_nan.at<float>(1, 1) = std::nanf("");
  expect_error(Similarity(with_nan, s), "NaN");
  // KL of a constant map is defined: the uniform distribution. Uniform against uniform is 0.
  EXPECT_NEAR(*KlDivergence(constant, constant), 0.0, 1e-12);
}

}  // namespace
}  // namespace attslam::eval
