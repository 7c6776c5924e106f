// Instruction sets, CPU feature detection and the ATTSLAM_ISA override.
//
// Every SIMD kernel family has a scalar reference and one source file per ISA compiled with that ISA's flags
// only. A family's dispatch table is resolved once, when the object that owns it is built, from an Isa value:
// normally BestIsa(), or what ATTSLAM_ISA / a --isa flag forces, so tests can run every path this CPU has.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/status.h"

namespace attslam::kernels {

// The kernel families' common levels. Families may have finer variants inside a level (the int8 CNN picks
// VNNI over plain AVX2, dotprod over plain NEON, from CpuFeatures), but these are what a user forces.
enum class Isa { kScalar, kAvx2, kNeon };

struct CpuFeatures {
  // x86-64
  bool avx2 = false;  // with FMA, BMI2 and POPCNT, as every AVX2 CPU since Haswell has
  bool avx512bw = false;
  bool avx512vnni = false;
  bool avxvnni = false;
  // aarch64
  bool neon = false;
  bool neon_dotprod = false;
};

// Read once from CPUID / HWCAP; the result is immutable for the life of the process.
const CpuFeatures& DetectCpuFeatures();

bool IsaSupported(Isa isa, const CpuFeatures& cpu = DetectCpuFeatures());
// The fastest level this CPU runs.
Isa BestIsa(const CpuFeatures& cpu = DetectCpuFeatures());
// Every level this CPU runs, scalar first: what tests sweep.
std::vector<Isa> SupportedIsas(const CpuFeatures& cpu = DetectCpuFeatures());

std::string_view IsaName(Isa isa);
// "auto" -> BestIsa(); "scalar" | "avx2" | "neon" -> that level if this CPU has it, else an error naming it.
Result<Isa> ParseIsa(std::string_view name, const CpuFeatures& cpu = DetectCpuFeatures());
// The level to use at start-up: ATTSLAM_ISA when set (validated as ParseIsa does), BestIsa() otherwise.
Result<Isa> IsaFromEnvironment(const CpuFeatures& cpu = DetectCpuFeatures());

// "avx2 avx512bw avx512vnni" — for logs and benchmark headers.
std::string DescribeCpuFeatures(const CpuFeatures& cpu = DetectCpuFeatures());

}  // namespace attslam::kernels
