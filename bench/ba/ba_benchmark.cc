// kernels/ba benchmarks, one thread.
//   local_ba/attslam            ORB-SLAM's local BA on a local-window-size problem: 10 free + 5 fixed keyframes,
//                               2,000 points, ~12,000 observations (saliency weights, octaves, 5 % corrupted),
//                               5 iterations with Huber, outlier rejection, 10 without; one BundleAdjuster reused
//                               across calls, as a mapping thread holds it. It times exactly what local mapping
//                               runs: BundleAdjuster::RunLocalBundleAdjustment with LocalBaOptions defaults and an
//                               interrupt flag that is never raised (runtime/mapping/local_ba.cc).
//   local_ba/ceres_dense_schur  the same schedule with Ceres DENSE_SCHUR (automatic differentiation, angle-axis
//                               cameras; only ceres::Solve is timed, not building its problem)
//   pose_only/attslam           tracking's pose-only optimisation (4 rounds x 10 iterations), 300 observations
// Times are manual (only the call), report the median of the repetitions. local_ba/attslam carries
// ceres_dense_schur_ratio = median(attslam) / median(Ceres) of runs alternated in the same process.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <random>
#include <vector>

#include "kernels/ba/bundle_adjuster.h"
#include "kernels/ba/camera_models.h"
#include "kernels/ba/pose_optimizer.h"
#include "kernels/ba/rotation.h"
#include "kernels/ba/synthetic_problem.h"
#if defined(ATTSLAM_BENCH_HAVE_CERES)
#include "bench/ba/ceres_reference.h"
#endif

namespace {

using namespace attslam::kernels::ba;
using attslam::Result;
using Clock = std::chrono::steady_clock;

const SyntheticProblem& LocalWindow() {
  static const SyntheticProblem problem = [] {
    SyntheticOptions o;
    o.num_free_cameras = 10;
    o.num_fixed_cameras = 5;
    o.num_points = 2000;
    o.max_views = 12;  // ~12,400 observations
    o.corrupted_fraction = 0.05;
    o.seed = 42;
    return MakeSyntheticProblem(o);
  }();
  return problem;
}

// Mapping's options: LocalMapperOptions::local_ba is a default LocalBaOptions (one solver thread).
LocalBaOptions LocalOptions() { return LocalBaOptions{}; }

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void BM_LocalBaAttslam(benchmark::State& state) {
  BundleAdjuster ba;
  const LocalBaOptions options = LocalOptions();
  const std::atomic<bool> interrupt{false};  // mapping hands the pipeline's flag; tracking never raises it here
  LocalBaSummary last;
  for (auto _ : state) {
    Problem p = LocalWindow().initial;
    const auto t0 = Clock::now();
    Result<LocalBaSummary> s = ba.RunLocalBundleAdjustment(options, &p, &interrupt);
    state.SetIterationTime(Seconds(t0, Clock::now()));
    if (!s.ok() || s->second_stage != SecondStage::kRan) {
      state.SkipWithError(s.ok() ? s->second_status.ToString().c_str() : s.status().ToString().c_str());
      return;
    }
    last = *s;
  }
  state.counters["observations"] = static_cast<double>(LocalWindow().initial.observations.size());
  state.counters["iterations"] = last.first.iterations + last.second.iterations;
  state.counters["outliers"] = last.outliers_final;
  state.counters["final_cost"] = last.second.final_cost;
#if defined(ATTSLAM_BENCH_HAVE_CERES)
  std::vector<double> ours, theirs;
  for (int r = 0; r < 11; ++r) {
    Problem a = LocalWindow().initial, b = LocalWindow().initial;
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(ba.RunLocalBundleAdjustment(options, &a, &interrupt));
    ours.push_back(Seconds(t0, Clock::now()));
    theirs.push_back(attslam::bench::CeresLocalBundleAdjustment(options, ceres::DENSE_SCHUR, &b));
  }
  state.counters["ceres_dense_schur_ratio"] = Median(ours) / Median(theirs);
#endif
}

#if defined(ATTSLAM_BENCH_HAVE_CERES)
void BM_LocalBaCeresDenseSchur(benchmark::State& state) {
  const LocalBaOptions options = LocalOptions();
  for (auto _ : state) {
    Problem p = LocalWindow().initial;
    state.SetIterationTime(attslam::bench::CeresLocalBundleAdjustment(options, ceres::DENSE_SCHUR, &p));
  }
}
#endif

struct PoseScene {
  Camera initial;
  std::vector<PoseObservation> obs;
};

const PoseScene& Scene() {
  static const PoseScene scene = [] {
    PoseScene s;
    std::mt19937_64 gen(5);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::normal_distribution<double> N(0.0, 1.0);
    Camera truth;
    truth.intrinsics = {458.654, 457.296, 367.215, 248.375};
    const CameraState cs = CameraState::From(truth);
    for (int i = 0; i < 300; ++i) {
      PoseObservation o;
      o.p_w = Eigen::Vector3d((U(gen) - 0.5) * 4, (U(gen) - 0.5) * 2.5, 2 + 6 * U(gen));
      Eigen::Vector2d r;
      PinholeModel::Residual(cs, o.p_w, Eigen::Vector2d::Zero(), &r);
      const double sigma = std::pow(1.2, static_cast<int>(U(gen) * 4));
      o.information = 1.0 / (sigma * sigma);
      o.uv = r + sigma * Eigen::Vector2d(N(gen), N(gen)) +
             (U(gen) < 0.1 ? Eigen::Vector2d(30, -20) : Eigen::Vector2d::Zero());
      o.weight = 0.2 + 0.8 * U(gen);
      s.obs.push_back(o);
    }
    s.initial = truth;
    s.initial.q_c_w = ExpSO3(Eigen::Vector3d(0.01, -0.02, 0.01)) * truth.q_c_w;
    s.initial.t_c_w = Eigen::Vector3d(0.03, -0.02, 0.05);
    return s;
  }();
  return scene;
}

void BM_PoseOnlyAttslam(benchmark::State& state) {
  const PoseOptimizerOptions options;
  for (auto _ : state) {
    Camera cam = Scene().initial;
    std::vector<PoseObservation> obs = Scene().obs;
    const auto t0 = Clock::now();
    Result<PoseOptimizerResult> r = OptimizePose(options, &cam, &obs);
    state.SetIterationTime(Seconds(t0, Clock::now()));
    benchmark::DoNotOptimize(r);
  }
}

BENCHMARK(BM_LocalBaAttslam)
    ->Name("local_ba/attslam")
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true)
    ->MinTime(0.5);
#if defined(ATTSLAM_BENCH_HAVE_CERES)
BENCHMARK(BM_LocalBaCeresDenseSchur)
    ->Name("local_ba/ceres_dense_schur")
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true)
    ->MinTime(0.5);
#endif
BENCHMARK(BM_PoseOnlyAttslam)
    ->Name("pose_only/attslam")
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
