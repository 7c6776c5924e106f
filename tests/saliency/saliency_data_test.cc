// The shipped lite SalNavNet on real data: int8 against its fp32 reference on real video (saliency/video) and EuRoC
// frames, and quality on the held-out fixation images (the split train_lite.py wrote) against the centre-bias and
// spectral-residual baselines. The figures are printed as well as asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "runtime/eval/saliency_eval.h"
#include "runtime/eval/saliency_metrics.h"
#include "runtime/saliency/saliency_source.h"
#include "tests/support/test_data.h"

namespace attslam::saliency {
namespace {

namespace fs = std::filesystem;

const std::string kModelDir = ATTSLAM_SOURCE_DIR "/quantized_models/salnavnet";
const std::string kLiteF32 = kModelDir + "/salnavnet_lite_f32.safetensors";
const std::string kLiteInt8 = kModelDir + "/salnavnet_lite_int8.safetensors";

// The frames of `dir` (sorted) run as one clip through the fp32 and the int8 lite model; CC of the two frame-size
// maps per frame.
std::vector<double> Int8AgainstF32(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".jpg") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  auto f32 = SalNavNetSaliency::Load(kLiteF32);
  auto q8 = SalNavNetSaliency::Load(kLiteInt8);
  EXPECT_TRUE(f32.ok() && q8.ok());
  std::vector<double> ccs;
  if (!f32.ok() || !q8.ok()) return ccs;
  cv::Mat a, b;
  for (const fs::path& p : files) {
    const cv::Mat img = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
    EXPECT_FALSE(img.empty()) << p;
    if (img.empty()) continue;
    EXPECT_TRUE((*f32)->Predict(img, a).ok());
    EXPECT_TRUE((*q8)->Predict(img, b).ok());
    auto cc = eval::CorrelationCoefficient(a, b);
    EXPECT_TRUE(cc.ok());
    ccs.push_back(cc.ok() ? *cc : 0.0);
  }
  return ccs;
}

TEST(SaliencyData, Int8MatchesF32OnRealFrames) {
  ATTSLAM_REQUIRE_SHARED_DATA(video, "saliency/video");
  ATTSLAM_REQUIRE_SHARED_DATA(euroc, "euroc/V1_01_micro/mav0/cam0/data");
  for (const fs::path& dir : {video / "ex1", video / "ex2", euroc}) {
    const std::vector<double> ccs = Int8AgainstF32(dir);
    ASSERT_GE(ccs.size(), 90u) << dir;
    double mean = 0;
    for (double c : ccs) mean += c;
    mean /= static_cast<double>(ccs.size());
    const double lo = *std::min_element(ccs.begin(), ccs.end());
    std::printf("%s: %zu frames, int8 vs f32 CC mean %.4f min %.4f\n", dir.string().c_str(), ccs.size(), mean, lo);
    EXPECT_GE(mean, 0.98) << dir;
    EXPECT_GE(lo, 0.95) << dir;
  }
}

TEST(SaliencyData, LiteModelBeatsCentreBiasAndSpectralResidualOnHeldOutImages) {
  ATTSLAM_REQUIRE_SHARED_DATA(data, "saliency");
  auto samples = eval::ReadSaliencySplit(kModelDir + "/split.csv", data);
  ASSERT_TRUE(samples.ok()) << samples.status().message();
  auto net = SalNavNetSaliency::Load(kLiteInt8);
  ASSERT_TRUE(net.ok()) << net.status().message();
  CenterBiasSaliency centre;
  SpectralResidualSaliency spectral;
  auto score = [&](SaliencySource& s) {
    auto rows = eval::EvaluateSaliency(s, *samples);
    EXPECT_TRUE(rows.ok()) << rows.status().message();
    const eval::SaliencyEvalRow r = rows.ok() ? rows->back() : eval::SaliencyEvalRow{};
    std::printf("%-28s %3d images: CC %.3f NSS %.3f KL %.3f SIM %.3f AUC-Judd %.3f\n", s.name().c_str(), r.images,
                r.mean.cc, r.mean.nss, r.mean.kl, r.mean.sim, r.mean.auc_judd);
    return r;
  };
  const eval::SaliencyEvalRow lite = score(**net), cb = score(centre), sr = score(spectral);
  EXPECT_EQ(lite.images, 112);
  EXPECT_EQ(lite.images_with_fixations, 100);
  EXPECT_GT(lite.mean.cc, cb.mean.cc);
  EXPECT_GT(lite.mean.nss, cb.mean.nss);
  EXPECT_GT(lite.mean.cc, sr.mean.cc);
  EXPECT_GT(lite.mean.nss, sr.mean.nss);
}

}  // namespace
}  // namespace attslam::saliency
