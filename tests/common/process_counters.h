#pragma once
// The process's own resource counters, for benchmarks (getrusage).
#include <sys/resource.h>

namespace r3m::testing {

/// Minor page faults of the process so far.
inline long minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

/// MiB of the process's peak resident memory so far.
inline double peak_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

}  // namespace r3m::testing
