// ORB extraction per frame on the 95 real EuRoC V1_01 frames (752x480; 1000 features, 8 levels, scale 1.2), one
// thread: every ISA of our extractor and cv::ORB::detectAndCompute, in the same process. Each benchmark iteration
// extracts one frame (cycling through them). Counters: keypoints per frame, and the medians over 3 passes in which
// every frame goes through this variant and then cv::ORB, with the median over passes of their ratio (the
// acceptance figure; frontend::ProfileOrbAgainstOpenCv).
//
//   ATTSLAM_SHARED_DATA=../shared/data build/release/bin/orb_benchmark --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kernels/common/isa.h"
#include "runtime/frontend/orb_adapter.h"
#include "runtime/frontend/orb_profile.h"

namespace {

using attslam::kernels::Isa;
using attslam::kernels::orb::OrbExtractor;
using attslam::kernels::orb::OrbExtractorOptions;
using attslam::kernels::orb::OrbFeatures;

struct FrameSet {
  std::vector<cv::Mat> frames;
  std::string error;
};

const FrameSet& Frames() {
  static const FrameSet set = [] {
    FrameSet s;
    const char* env = std::getenv("ATTSLAM_SHARED_DATA");
    const std::filesystem::path root = env != nullptr ? env : ATTSLAM_SHARED_DATA_DEFAULT;
    auto frames = attslam::frontend::LoadImageFolder(root / "euroc/V1_01_micro/mav0/cam0/data");
    if (frames.ok()) {
      s.frames = std::move(*frames);
    } else {
      s.error = frames.status().ToString() + " (set ATTSLAM_SHARED_DATA)";
    }
    return s;
  }();
  return set;
}

template <typename Fn>
double MedianMsOverFrames(const std::vector<cv::Mat>& frames, Fn&& extract) {
  std::vector<double> ms;
  for (const cv::Mat& im : frames) {
    const auto t0 = std::chrono::steady_clock::now();
    extract(im);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return attslam::frontend::Summarize(ms).median_ms;
}

double OpenCvMedianMs(const std::vector<cv::Mat>& frames) {
  cv::Ptr<cv::ORB> orb = attslam::frontend::MakeOpenCvOrb(OrbExtractorOptions{});
  std::vector<cv::KeyPoint> k;
  cv::Mat d;
  return MedianMsOverFrames(frames, [&](const cv::Mat& im) { orb->detectAndCompute(im, cv::noArray(), k, d); });
}

void BM_Attslam(benchmark::State& state, Isa isa) {
  const FrameSet& set = Frames();
  if (set.frames.empty()) {
    state.SkipWithError(set.error.c_str());
    return;
  }
  auto ex = std::move(OrbExtractor::Create(OrbExtractorOptions{}, isa)).value();
  OrbFeatures f;
  for (const cv::Mat& im : set.frames) (void)attslam::frontend::ExtractOrb(*ex, im, &f);  // size the buffers
  std::size_t i = 0, keypoints = 0;
  for (auto _ : state) {
    (void)attslam::frontend::ExtractOrb(*ex, set.frames[i++ % set.frames.size()], &f);
    keypoints += f.size();
    benchmark::DoNotOptimize(f.descriptors.data());
  }
  state.counters["keypoints"] = static_cast<double>(keypoints) / static_cast<double>(std::max<std::size_t>(i, 1));
  // Frame by frame alternately with cv::ORB, 3 passes: the median over passes of the ratio of medians.
  auto c = attslam::frontend::ProfileOrbAgainstOpenCv(*ex, set.frames, 3);
  if (!c.ok()) {
    state.SkipWithError(c.status().ToString().c_str());
    return;
  }
  state.counters["median_ms"] = c->ours.total.median_ms;
  state.counters["opencv_median_ms"] = c->theirs.total.median_ms;
  state.counters["ratio_vs_opencv"] = c->median_pass_ratio;
}

void BM_OpenCv(benchmark::State& state) {
  const FrameSet& set = Frames();
  if (set.frames.empty()) {
    state.SkipWithError(set.error.c_str());
    return;
  }
  cv::Ptr<cv::ORB> orb = attslam::frontend::MakeOpenCvOrb(OrbExtractorOptions{});
  std::vector<cv::KeyPoint> k;
  cv::Mat d;
  for (const cv::Mat& im : set.frames) orb->detectAndCompute(im, cv::noArray(), k, d);
  std::size_t i = 0, keypoints = 0;
  for (auto _ : state) {
    orb->detectAndCompute(set.frames[i++ % set.frames.size()], cv::noArray(), k, d);
    keypoints += k.size();
    benchmark::DoNotOptimize(d.data);
  }
  state.counters["keypoints"] = static_cast<double>(keypoints) / static_cast<double>(std::max<std::size_t>(i, 1));
  state.counters["median_ms"] = OpenCvMedianMs(set.frames);
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as tracking has
  for (Isa isa : attslam::kernels::SupportedIsas()) {
    benchmark::RegisterBenchmark(("orb_euroc_752x480/attslam_" + std::string(attslam::kernels::IsaName(isa))).c_str(),
                                 BM_Attslam, isa)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("orb_euroc_752x480/opencv", BM_OpenCv)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
