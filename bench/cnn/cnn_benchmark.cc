// Per-layer GMAC/s of the int8 conv kernels on the SalNavNet shapes at 192x256, full width and lite (x0.25), and
// one whole int8 frame per variant. Every variant this CPU has runs in the same process as the scalar reference;
// the table at the end gives each variant's speed-up over scalar per layer.
//
//   cnn_benchmark --benchmark_filter=lite       (the scalar full-width layers take seconds per iteration)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "kernels/cnn/qu8_conv.h"
#include "kernels/cnn/salnavnet.h"
#include "kernels/cnn/salnavnet_q8.h"

namespace attslam::kernels::cnn {
namespace {

struct Layer {
  std::string name;
  int h, w, k, cin, cout;
};

std::vector<Layer> DistinctLayers(const NetworkConfig& config) {
  const auto specs = ConvSpecs(config);
  std::vector<Layer> out;
  int h = config.height, w = config.width;
  for (const GraphOp& op : GraphOps()) {
    if (op.kind == GraphOp::kMaxPool) h /= 2, w /= 2;
    if (op.kind == GraphOp::kUpsample) h *= 2, w *= 2;
    if (op.kind != GraphOp::kConv) continue;
    const ConvSpec& s = specs[op.conv];
    bool seen = false;
    for (const Layer& l : out) seen |= l.h == h && l.w == w && l.k == s.k && l.cin == s.cin && l.cout == s.cout;
    if (seen) continue;
    out.push_back({"conv" + std::to_string(op.conv) + "_" + std::to_string(h) + "x" + std::to_string(w) + "_" +
                       std::to_string(s.cin) + "to" + std::to_string(s.cout) + "_k" + std::to_string(s.k),
                   h, w, s.k, s.cin, s.cout});
  }
  return out;
}

void BM_Conv(benchmark::State& state, Layer l, QVariant v) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> ad(0, 255), wd(-127, 127);
  QConvWeights q;
  q.k = l.k, q.cin = l.cin, q.cout = l.cout;
  q.w.resize(static_cast<std::size_t>(l.cout) * l.k * l.k * l.cin);
  for (auto& x : q.w) x = static_cast<std::int8_t>(wd(rng));
  q.bias.assign(l.cout, 100);
  q.requant.assign(l.cout, MakeRequant(1e-4));
  const PackedConv pw = PackConv(q, v);
  const int cp = RoundUp(l.cin, 4), pad = l.k == 3 ? 1 : 0;
  std::vector<std::uint8_t> in(static_cast<std::size_t>(l.h + 2 * pad) * (l.w + 2 * pad) * cp);
  for (auto& x : in) x = static_cast<std::uint8_t>(ad(rng));
  const int op = RoundUp(l.cout, 4);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(l.h) * l.w * op);
  QConvArgs a;
  a.in = in.data(), a.in_row_stride = static_cast<std::size_t>(l.w + 2 * pad) * cp, a.in_pixel_stride = cp;
  a.out_h = l.h, a.out_w = l.w, a.out_u8 = out.data();
  a.out_row_stride = static_cast<std::size_t>(l.w) * op, a.out_pixel_stride = op;
  const QConvFn fn = SelectQConv(v);
  for (auto _ : state) {
    fn(a, pw);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double macs = static_cast<double>(l.h) * l.w * l.k * l.k * l.cin * l.cout;
  state.counters["GMAC/s"] =
      benchmark::Counter(macs * 1e-9 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Frame(benchmark::State& state, NetworkConfig c, QVariant v) {
  const NetworkWeights w = RandomNetworkWeights(c, 1);
  ActivationRanges r;
  for (float& m : r.max_out) m = 4.0f;
  const auto q = QuantizeNetwork(c, w, r);
  NetworkQ8 net(c, *q, v);
  std::vector<std::uint8_t> img(static_cast<std::size_t>(c.height) * c.width * 3, 90);
  for (std::size_t i = 0; i < img.size(); ++i) img[i] = static_cast<std::uint8_t>((i * 7919) >> 5);
  for (auto _ : state) benchmark::DoNotOptimize(net.Forward(img.data()).v.data());
  state.counters["GMAC/s"] =
      benchmark::Counter(NetworkMacs(c) * 1e-9 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Console output plus, at the end, each run's CPU time relative to the scalar run of the same layer (CPU time:
// on a shared machine the wall time also counts other processes). GMAC/s counters are per CPU second too.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const std::string& name = r.run_name.function_name;  // without the /min_time suffix
      const auto slash = name.rfind('/');
      times_[name.substr(0, slash)][name.substr(slash + 1)] = r.GetAdjustedCPUTime();
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nspeed-up over scalar (same run):\n");
    for (const auto& [layer, by_variant] : times_) {
      const auto s = by_variant.find("scalar");
      if (s == by_variant.end()) continue;
      std::printf("  %-48s", layer.c_str());
      for (const auto& [variant, t] : by_variant) {
        if (variant != "scalar") std::printf("  %s %.1fx", variant.c_str(), s->second / t);
      }
      std::printf("\n");
    }
  }

 private:
  std::map<std::string, std::map<std::string, double>> times_;
};

}  // namespace
}  // namespace attslam::kernels::cnn

int main(int argc, char** argv) {
  using namespace attslam::kernels::cnn;
  benchmark::Initialize(&argc, argv);
  std::printf("cpu: %s\n", attslam::kernels::DescribeCpuFeatures().c_str());
  for (float m : {1.0f, 0.25f}) {
    NetworkConfig c;
    c.width_multiplier = m;
    const std::string tag = m == 1.0f ? "full" : "lite";
    for (const Layer& l : DistinctLayers(c)) {
      for (QVariant v : SupportedQVariants()) {
        benchmark::RegisterBenchmark(("conv/" + tag + "/" + l.name + "/" + std::string(QVariantName(v))).c_str(),
                                     BM_Conv, l, v)
            ->Unit(benchmark::kMillisecond)
            ->MinTime(0.2);
      }
    }
    for (QVariant v : SupportedQVariants()) {
      benchmark::RegisterBenchmark(("frame/" + tag + "/192x256/" + std::string(QVariantName(v))).c_str(), BM_Frame, c,
                                   v)
          ->Unit(benchmark::kMillisecond)
          ->MinTime(0.5);
    }
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
