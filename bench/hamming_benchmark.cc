// Hamming one-to-many over a 2,000-descriptor database (a local-map search) for every ISA this CPU runs.
// Counters: descriptors/s, and the speed-up over the scalar reference measured in the same process.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>
#include <vector>

#include "kernels/orb/hamming.h"

namespace {

using namespace attslam::kernels;

constexpr std::size_t kDb = 2000;

const std::vector<std::uint8_t>& Database() {
  static const std::vector<std::uint8_t> db = [] {
    std::mt19937 rng(1);
    std::vector<std::uint8_t> v(orb::kDescriptorBytes * (kDb + 1));
    for (auto& b : v) b = static_cast<std::uint8_t>(rng());
    return v;
  }();
  return db;
}

double NsPerCall(const orb::HammingKernels& k, int reps) {
  const auto& db = Database();
  std::vector<std::uint32_t> out(kDb);
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) {
    k.many(db.data() + kDb * 32, db.data(), kDb, 32, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / reps;
}

void BM_HammingMany(benchmark::State& state, Isa isa) {
  const orb::HammingKernels k = orb::SelectHammingKernels(isa);
  const auto& db = Database();
  std::vector<std::uint32_t> out(kDb);
  for (auto _ : state) {
    k.many(db.data() + kDb * 32, db.data(), kDb, 32, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long long>(kDb));
  const double scalar_ns = NsPerCall(orb::SelectHammingKernels(Isa::kScalar), 2000);
  const double this_ns = NsPerCall(k, 2000);
  state.counters["speedup_vs_scalar"] = scalar_ns / this_ns;
}

int Register() {
  for (Isa isa : SupportedIsas()) {
    benchmark::RegisterBenchmark(("hamming256_many_2000/" + std::string(IsaName(isa))).c_str(), BM_HammingMany,
                                 isa);
  }
  return 0;
}
const int kRegistered = Register();

}  // namespace

BENCHMARK_MAIN();
