// int8 SalNavNet: per-layer GMAC/s of the conv kernels on the SalNavNet shapes at 192x256 (full width and lite
// x0.25) against the ISA's int8 peak, whole frames per variant (full and lite at 192x256, and the shipped lite
// model at 96x128), and the non-conv ops (pool, upsample, lambda, EMA) per variant. Every variant this CPU has runs
// in the same process as the scalar reference; the tables at the end give each variant's speed-up over scalar and
// each conv layer's % of peak.
//
//   cnn_benchmark --benchmark_filter='conv/full/.*/(avx|neon)'   (the scalar full-width layers take seconds each)
//   cnn_benchmark --benchmark_filter='frame/|ops/'
//
// Peak = measured core clock x the documented int8 MACs per cycle of the instruction sequence each variant's inner
// loop is built on (PeakMacsPerCycle). The clock is timed, not read: a chain of dependent 1-cycle-latency integer
// ADDs (latency 1 on every x86-64 and Armv8 core) over thread CPU time, best of 7; /proc/cpuinfo's "cpu MHz" is
// printed beside it for reference (on a VM it is often the nominal, not the boost, clock).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "kernels/cnn/qu8_conv.h"
#include "kernels/cnn/salnavnet.h"
#include "kernels/cnn/salnavnet_q8.h"

namespace attslam::kernels::cnn {
namespace {

double ThreadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// GHz from 8 dependent ADDs per iteration (the loop counter is a separate, parallel chain).
double MeasureCoreGhz() {
  constexpr long kIters = 1L << 23;
  double best = 0.0;
  for (int rep = 0; rep < 7; ++rep) {
    std::uint64_t x = 0;
    const double t0 = ThreadSeconds();
    for (long i = 0; i < kIters; ++i) {
#if defined(__x86_64__)
      asm volatile(
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
          : "+r"(x));
#elif defined(__aarch64__)
      asm volatile(
          "add %0, %0, #1\n\tadd %0, %0, #1\n\tadd %0, %0, #1\n\tadd %0, %0, #1\n\t"
          "add %0, %0, #1\n\tadd %0, %0, #1\n\tadd %0, %0, #1\n\tadd %0, %0, #1"
          : "+r"(x));
#else
      x = x * 3 + 1;  // unknown ISA: a rough multiply chain, labelled as such below
#endif
    }
    benchmark::DoNotOptimize(x);
    const double s = ThreadSeconds() - t0;
    if (s > 0.0) best = std::max(best, 8.0 * static_cast<double>(kIters) / s * 1e-9);
  }
  return best;
}

std::string CpuInfoField(const std::string& key) {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(key, 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "";
}

// int8 MACs per cycle (one core) of the instruction each variant's conv inner loop is built on, at its documented
// reciprocal throughput (Agner Fog, "Instruction tables", AMD Zen 4 / Zen 5 and Intel Golden Cove sections;
// uops.info; Arm Cortex-A76 Software Optimization Guide):
//   avx512vnni  VPDPBUSD zmm, 64 MACs: Zen 5 (family 1Ah, 512-bit datapath) 2 per cycle -> 128; Zen 4 (family 19h)
//               splits a zmm op into two 256-bit halves, 1 per cycle -> 64 (used for every other CPU too).
//   avxvnni     VPDPBUSD ymm, 32 MACs, 2 per cycle (Zen 5, Golden Cove) -> 64.
//   avx2        VPMADDWD ymm on int16-widened pairs (qu8_conv_avx2.cc), 16 MACs, 2 per cycle -> 32; the VPADDD that
//               follows each one issues on the other vector ALUs.
//   neon        SMLAL / SMLAL2 (by element, int16 -> int32), 4 MACs, 2 per cycle (Cortex-A76) -> 8.
//   neondot     SDOT (128-bit), 16 MACs, 2 per cycle (Cortex-A76) -> 32.
double PeakMacsPerCycle(QVariant v) {
  switch (v) {
    case QVariant::kAvx512Vnni:
      return CpuInfoField("vendor_id") == "AuthenticAMD" && CpuInfoField("cpu family") == "26" ? 128.0 : 64.0;
    case QVariant::kAvxVnni:
      return 64.0;
    case QVariant::kAvx2:
      return 32.0;
    case QVariant::kNeon:
      return 8.0;
    case QVariant::kNeonDot:
      return 32.0;
    case QVariant::kScalar:
      return 1.0;  // one multiply-add per cycle: only for completeness
  }
  return 1.0;
}

struct Layer {
  std::string name;
  int h, w, k, cin, cout;
  double macs() const { return static_cast<double>(h) * w * k * k * cin * cout; }
};

// A conv layer is "large" when it has at least a quarter of the MACs of the largest layer of its configuration:
// these 3x3 layers carry almost all of a frame's work and are what the >= 40 % of peak bar is about.
struct LayerInfo {
  double macs = 0.0;
  bool large = false;
  int order = 0;  // registration (graph) order, for the table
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
  state.counters["GMAC/s"] =
      benchmark::Counter(l.macs() * 1e-9 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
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

// The non-conv ops of one frame of `c`, all instances of one kind per iteration, at the shapes and channel padding
// NetworkQ8 uses (pool and upsample on the 4-aligned activations; lambda on the encoder output with the config's
// displacement; EMA on the EMA conv's accumulators).
enum class OpKind { kMaxPool, kUpsample, kLambda, kEma };

void BM_Op(benchmark::State& state, NetworkConfig c, OpKind kind, QVariant v) {
  const auto specs = ConvSpecs(c);
  struct Shape {
    int h, w, ch;
  };
  std::vector<Shape> shapes;
  int h = c.height, w = c.width, ch = 4;
  for (const GraphOp& op : GraphOps()) {
    if (op.kind == GraphOp::kMaxPool && kind == OpKind::kMaxPool) shapes.push_back({h, w, ch});
    if (op.kind == GraphOp::kUpsample && kind == OpKind::kUpsample) shapes.push_back({h, w, ch});
    if (op.kind == GraphOp::kMaxPool) h /= 2, w /= 2;
    if (op.kind == GraphOp::kUpsample) h *= 2, w *= 2;
    if (op.kind != GraphOp::kConv) continue;
    ch = RoundUp(specs[op.conv].cout, 4);
    if (op.conv == kNumEncoderConvs - 1 && kind == OpKind::kLambda) shapes.push_back({h, w, specs[op.conv].cout});
    if (op.conv == kEmaConv && kind == OpKind::kEma) shapes.push_back({h, w, specs[op.conv].cout});
  }
  std::size_t max_in = 0;
  for (const Shape& s : shapes) max_in = std::max(max_in, static_cast<std::size_t>(s.h) * s.w * s.ch);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> bd(0, 255), ad(-200000, 200000);
  std::vector<std::uint8_t> a(max_in), b(max_in), out(4 * max_in);
  for (std::size_t i = 0; i < max_in; ++i) a[i] = static_cast<std::uint8_t>(bd(rng)), b[i] = a[(i * 13) % max_in];
  std::vector<std::int32_t> acc(max_in);
  for (auto& x : acc) x = ad(rng);
  std::vector<float> ema_state(max_in, 1.0f), scale(max_in, 1e-3f);
  const QOps ops = SelectQOps(v);
  float lambda_sum = 0.0f;
  for (auto _ : state) {
    for (const Shape& s : shapes) {
      const std::size_t rs = static_cast<std::size_t>(s.w) * s.ch;
      switch (kind) {
        case OpKind::kMaxPool:
          ops.maxpool2x2(a.data(), rs, s.ch, s.h, s.w, s.ch, out.data(), rs / 2, s.ch);
          break;
        case OpKind::kUpsample:
          ops.upsample2x(a.data(), rs, s.ch, s.h, s.w, s.ch, out.data(), 2 * rs, s.ch);
          break;
        case OpKind::kLambda:
          lambda_sum += ops.similarity_lambda(a.data(), b.data(), s.h, s.w, s.ch, c.max_displacement);
          break;
        case OpKind::kEma:
          ops.ema_relu(acc.data(), scale.data(), s.h, s.w, s.ch, 0.7f, 0.5f, ema_state.data(), out.data(), rs, s.ch);
          break;
      }
    }
    benchmark::DoNotOptimize(lambda_sum);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}

// Console output plus, at the end, (1) each run's CPU time relative to the scalar run of the same item and (2) per
// conv layer, each variant's GMAC/s against its peak (CPU time: on a shared machine the wall time also counts
// other processes; the GMAC/s counters are per CPU second too).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  RatioReporter(double ghz, std::map<std::string, LayerInfo> layers) : ghz_(ghz), layers_(std::move(layers)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      // Single runs, or the median of --benchmark_repetitions (reported after the repetitions, so it wins).
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      const std::string& name = r.run_name.function_name;  // without the /min_time suffix
      const auto slash = name.rfind('/');
      const std::string item = name.substr(0, slash), variant = name.substr(slash + 1);
      times_[item][variant] = r.GetAdjustedCPUTime();
      const auto c = r.counters.find("GMAC/s");
      if (item.rfind("conv/", 0) == 0 && c != r.counters.end()) gmacs_[item][variant] = c->second.value;
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nspeed-up over scalar (same run, CPU time):\n");
    for (const auto& [item, by_variant] : times_) {
      const auto s = by_variant.find("scalar");
      if (s == by_variant.end()) continue;
      std::printf("  %-48s", item.c_str());
      for (const auto& [variant, t] : by_variant) {
        if (variant != "scalar") std::printf("  %s %.1fx", variant.c_str(), s->second / t);
      }
      std::printf("\n");
    }
    if (gmacs_.empty()) return;
    std::printf(
        "\nconv layers against the int8 peak (clock %.2f GHz measured; * = large 3x3 layer, >= 1/4 of the "
        "largest layer's MACs):\n",
        ghz_);
    std::printf("  %-42s %8s  %-10s %9s %9s %6s\n", "layer", "MMAC", "variant", "GMAC/s", "peak", "%");
    std::vector<std::string> items;
    for (const auto& entry : gmacs_) items.push_back(entry.first);
    auto order = [this](const std::string& item) {
      const auto it = layers_.find(item);
      return it == layers_.end() ? 1 << 30 : it->second.order;
    };
    std::stable_sort(items.begin(), items.end(),
                     [&](const std::string& x, const std::string& y) { return order(x) < order(y); });
    for (const std::string& item : items) {
      const auto& by_variant = gmacs_[item];
      const auto info = layers_.find(item);
      const bool large = info != layers_.end() && info->second.large;
      const double mmac = info != layers_.end() ? info->second.macs * 1e-6 : 0.0;
      for (const auto& [variant, g] : by_variant) {
        double peak = 0.0;
        for (QVariant v : SupportedQVariants()) {
          if (QVariantName(v) == variant) peak = PeakMacsPerCycle(v) * ghz_;
        }
        std::printf("  %-42s %8.1f  %-10s %9.1f %9.1f %5.1f%%\n", (item.substr(5) + (large ? " *" : "")).c_str(), mmac,
                    variant.c_str(), g, peak, peak > 0.0 ? 100.0 * g / peak : 0.0);
      }
    }
  }

 private:
  double ghz_;
  std::map<std::string, LayerInfo> layers_;
  std::map<std::string, std::map<std::string, double>> times_;
  std::map<std::string, std::map<std::string, double>> gmacs_;
};

}  // namespace
}  // namespace attslam::kernels::cnn

int main(int argc, char** argv) {
  using namespace attslam::kernels::cnn;
  benchmark::Initialize(&argc, argv);
  const double ghz = MeasureCoreGhz();
  std::printf("cpu: %s; %s family %s; core clock %.2f GHz measured (dependent ADD chain), /proc/cpuinfo %s MHz\n",
              attslam::kernels::DescribeCpuFeatures().c_str(), CpuInfoField("vendor_id").c_str(),
              CpuInfoField("cpu family").c_str(), ghz, CpuInfoField("cpu MHz").c_str());
  for (QVariant v : SupportedQVariants()) {
    std::printf("  %-10s peak %6.1f int8 MAC/cycle = %7.1f GMAC/s\n", std::string(QVariantName(v)).c_str(),
                PeakMacsPerCycle(v), PeakMacsPerCycle(v) * ghz);
  }
  std::map<std::string, LayerInfo> layers;
  auto reg = [](const std::string& name, auto fn, double min_time, auto... args) {
    benchmark::RegisterBenchmark(name.c_str(), fn, args...)->Unit(benchmark::kMillisecond)->MinTime(min_time);
  };
  for (float m : {1.0f, 0.25f}) {
    NetworkConfig c;
    c.width_multiplier = m;
    const std::string tag = m == 1.0f ? "full" : "lite";
    const auto distinct = DistinctLayers(c);
    double largest = 0.0;
    for (const Layer& l : distinct) largest = std::max(largest, l.macs());
    for (const Layer& l : distinct) {
      layers["conv/" + tag + "/" + l.name] = {l.macs(), l.k == 3 && l.macs() >= 0.25 * largest,
                                              static_cast<int>(layers.size())};
      for (QVariant v : SupportedQVariants()) {
        reg("conv/" + tag + "/" + l.name + "/" + std::string(QVariantName(v)), BM_Conv, 0.2, l, v);
      }
    }
    for (QVariant v : SupportedQVariants()) {
      reg("frame/" + tag + "/192x256/" + std::string(QVariantName(v)), BM_Frame, 0.5, c, v);
    }
  }
  // The shipped lite model: x0.25 at 96x128.
  NetworkConfig lite;
  lite.width_multiplier = 0.25f, lite.height = 96, lite.width = 128;
  for (QVariant v : SupportedQVariants()) {
    reg("frame/lite/96x128/" + std::string(QVariantName(v)), BM_Frame, 0.5, lite, v);
  }
  const std::pair<OpKind, const char*> kinds[] = {{OpKind::kMaxPool, "maxpool"},
                                                  {OpKind::kUpsample, "upsample"},
                                                  {OpKind::kLambda, "lambda"},
                                                  {OpKind::kEma, "ema"}};
  NetworkConfig full;
  for (const auto& [tag, c] : {std::pair<std::string, NetworkConfig>{"full/192x256", full}, {"lite/96x128", lite}}) {
    for (const auto& [kind, kname] : kinds) {
      for (QVariant v : SupportedQVariants()) {
        reg("ops/" + tag + "/" + kname + "/" + std::string(QVariantName(v)), BM_Op, 0.2, c, kind, v);
      }
    }
  }
  RatioReporter reporter(ghz, std::move(layers));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
