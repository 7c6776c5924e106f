#include "kernels/common/isa.h"

#include <cstdlib>

#if defined(__x86_64__) || defined(_M_X64)
#include <cpuid.h>
#define ATTSLAM_X86 1
#elif defined(__aarch64__)
#include <sys/auxv.h>
#define ATTSLAM_ARM64 1
#endif

namespace attslam::kernels {
namespace {

#if ATTSLAM_X86
// XGETBV: the OS must save the wide registers, or the instructions fault even where CPUID lists them.
unsigned long long ReadXcr0() {
  unsigned int eax = 0, edx = 0;
  __asm__ volatile("xgetbv" : "=a"(eax), "=d"(edx) : "c"(0));
  return (static_cast<unsigned long long>(edx) << 32) | eax;
}
#endif

CpuFeatures Detect() {
  CpuFeatures f;
#if ATTSLAM_X86
  unsigned int eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx)) return f;
  const bool osxsave = (ecx & bit_OSXSAVE) != 0;
  const bool fma = (ecx & bit_FMA) != 0;
  const bool popcnt = (ecx & bit_POPCNT) != 0;
  const unsigned long long xcr0 = osxsave ? ReadXcr0() : 0;
  const bool os_ymm = (xcr0 & 0x6) == 0x6;
  const bool os_zmm = (xcr0 & 0xe6) == 0xe6;
  if (__get_cpuid_max(0, nullptr) < 7) return f;
  __cpuid_count(7, 0, eax, ebx, ecx, edx);
  const bool avx2 = (ebx & bit_AVX2) != 0;
  const bool bmi2 = (ebx & bit_BMI2) != 0;
  f.avx2 = os_ymm && avx2 && fma && bmi2 && popcnt;
  f.avx512bw = f.avx2 && os_zmm && (ebx & bit_AVX512F) && (ebx & bit_AVX512BW) && (ebx & bit_AVX512VL);
  f.avx512vnni = f.avx512bw && (ecx & bit_AVX512VNNI);
  unsigned int eax1 = 0, ebx1 = 0, ecx1 = 0, edx1 = 0;
  __cpuid_count(7, 1, eax1, ebx1, ecx1, edx1);
  f.avxvnni = f.avx2 && (eax1 & (1u << 4));
#elif ATTSLAM_ARM64
  const unsigned long hwcap = getauxval(AT_HWCAP);
  f.neon = true;  // ASIMD is mandatory on aarch64
#ifdef HWCAP_ASIMDDP
  f.neon_dotprod = (hwcap & HWCAP_ASIMDDP) != 0;
#else
  f.neon_dotprod = (hwcap & (1ul << 20)) != 0;
#endif
#endif
  return f;
}

}  // namespace

const CpuFeatures& DetectCpuFeatures() {
  static const CpuFeatures kFeatures = Detect();  // thread-safe, computed once, never written again
  return kFeatures;
}

bool IsaSupported(Isa isa, const CpuFeatures& cpu) {
  switch (isa) {
    case Isa::kScalar: return true;
    case Isa::kAvx2: return cpu.avx2;
    case Isa::kNeon: return cpu.neon;
  }
  return false;
}

Isa BestIsa(const CpuFeatures& cpu) {
  if (cpu.avx2) return Isa::kAvx2;
  if (cpu.neon) return Isa::kNeon;
  return Isa::kScalar;
}

std::vector<Isa> SupportedIsas(const CpuFeatures& cpu) {
  std::vector<Isa> out;
  for (Isa isa : {Isa::kScalar, Isa::kAvx2, Isa::kNeon}) {
    if (IsaSupported(isa, cpu)) out.push_back(isa);
  }
  return out;
}

std::string_view IsaName(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return "scalar";
    case Isa::kAvx2: return "avx2";
    case Isa::kNeon: return "neon";
  }
  return "unknown";
}

Result<Isa> ParseIsa(std::string_view name, const CpuFeatures& cpu) {
  if (name == "auto") return BestIsa(cpu);
  for (Isa isa : {Isa::kScalar, Isa::kAvx2, Isa::kNeon}) {
    if (name != IsaName(isa)) continue;
    if (!IsaSupported(isa, cpu)) {
      return Status::Unsupported("ISA '" + std::string(name) + "' is not available on this CPU (it has: " +
                                 DescribeCpuFeatures(cpu) + ")");
    }
    return isa;
  }
  return Status::InvalidArgument("unknown ISA '" + std::string(name) + "': expected auto, scalar, avx2 or neon");
}

Result<Isa> IsaFromEnvironment(const CpuFeatures& cpu) {
  const char* forced = std::getenv("ATTSLAM_ISA");
  if (forced == nullptr || *forced == '\0') return BestIsa(cpu);
  Result<Isa> isa = ParseIsa(forced, cpu);
  if (!isa.ok()) return isa.status().WithContext("ATTSLAM_ISA");
  return isa;
}

std::string DescribeCpuFeatures(const CpuFeatures& cpu) {
  std::string s = "scalar";
  if (cpu.avx2) s += " avx2";
  if (cpu.avx512bw) s += " avx512bw";
  if (cpu.avx512vnni) s += " avx512vnni";
  if (cpu.avxvnni) s += " avxvnni";
  if (cpu.neon) s += " neon";
  if (cpu.neon_dotprod) s += " neon-dotprod";
  return s;
}

}  // namespace attslam::kernels
