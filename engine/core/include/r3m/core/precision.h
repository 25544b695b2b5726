#pragma once
/// Arithmetic precision of the heavy matmuls (CLIP and the style field), and
/// the run-time check that picks it: bf16 only where the CPU executes it
/// natively (emulated bf16 is slower than fp32).
#include <string>

namespace r3m {

enum class Precision {
  Auto,      ///< BFloat16 where cpu_bf16_support() names a native unit, else Float32
  Float32,   ///< fp32 everywhere (reference numerics)
  BFloat16,  ///< bf16 matmuls; LayerNorm, softmax, residuals, losses and optimizer state in fp32
};

/// The CPU's native bf16 unit as cpuid reports it and the OS enables it:
/// "AMX-BF16", "AVX512-BF16", or "" when there is none.
std::string cpu_bf16_support();

/// Auto resolved on this CPU; Float32 and BFloat16 are returned unchanged.
Precision effective_precision(Precision requested);

/// "auto", "fp32" or "bf16".
const char* precision_name(Precision precision);

/// Inverse of precision_name; throws ConfigError naming the accepted values.
Precision parse_precision(const std::string& name);

}  // namespace r3m
