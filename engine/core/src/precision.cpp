#include "r3m/core/precision.h"

#include <cpuid.h>

#include <cstdint>

#include "r3m/core/errors.h"
#include "r3m/core/printable.h"

namespace r3m {

namespace {

// XCR0: which register states the OS saves (and so lets programs use).
std::uint64_t enabled_xsave_features() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx) || !(ecx & (1u << 27))) return 0;  // no OSXSAVE
  std::uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (static_cast<std::uint64_t>(hi) << 32) | lo;
}

}  // namespace

std::string cpu_bf16_support() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx)) return "";
  const unsigned leaf7_edx = edx, max_subleaf = eax;
  const bool avx512f = ebx & (1u << 16);
  const std::uint64_t xcr0 = enabled_xsave_features();
  constexpr std::uint64_t kAvx512State = 0xE6;       // SSE, AVX, opmask, ZMM_Hi256, Hi16_ZMM
  constexpr std::uint64_t kAmxState = (3ull << 17);  // XTILECFG, XTILEDATA
  if ((leaf7_edx & (1u << 22)) && (xcr0 & kAmxState) == kAmxState) return "AMX-BF16";
  if (!avx512f || (xcr0 & kAvx512State) != kAvx512State || max_subleaf < 1) return "";
  __get_cpuid_count(7, 1, &eax, &ebx, &ecx, &edx);
  return (eax & (1u << 5)) ? "AVX512-BF16" : "";
}

Precision effective_precision(Precision requested) {
  if (requested != Precision::Auto) return requested;
  static const bool native = !cpu_bf16_support().empty();  // cpuid cannot change while we run
  return native ? Precision::BFloat16 : Precision::Float32;
}

const char* precision_name(Precision precision) {
  switch (precision) {
    case Precision::Auto:
      return "auto";
    case Precision::Float32:
      return "fp32";
    case Precision::BFloat16:
      return "bf16";
  }
  return "auto";
}

Precision parse_precision(const std::string& name) {
  for (Precision p : {Precision::Auto, Precision::Float32, Precision::BFloat16}) {
    if (name == precision_name(p)) return p;
  }
  throw ConfigError("precision must be auto, fp32 or bf16, got '" + printable(name, 40) + "'");
}

}  // namespace r3m
