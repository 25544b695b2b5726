#pragma once
/// The process's memory: what it uses, what it may still take, and how an
/// allocation failure reads.
#include <cstdint>
#include <exception>
#include <string>

namespace r3m {

/// The process's use now and at its peak, MiB (/proc/self/status).
struct MemoryUse {
  double resident = 0, peak_resident = 0;  ///< VmRSS, VmHWM
  double address = 0, peak_address = 0;    ///< VmSize, VmPeak
};
MemoryUse memory_use();

/// What the process may still take, MiB. Resident memory is bounded by the
/// system's MemAvailable and the cgroup's limit (v2 memory.max, v1
/// memory.limit_in_bytes) less its use; the address space by RLIMIT_AS less
/// VmSize. Unbounded reads as a huge value.
struct MemoryRoom {
  double resident = 0;
  double address = 0;
  std::string resident_limit = "MemAvailable";  ///< which bound gave `resident`
};
MemoryRoom memory_room();

/// std::bad_alloc, or libtorch's "can't allocate memory".
bool is_allocation_failure(const std::exception& e);

/// The bytes a failed allocation asked for (0 when its message does not say).
std::int64_t failed_allocation_bytes(const std::exception& e);

/// An exception's first line, without a library's frame list (c10::Error
/// carries its C++ backtrace in what()).
std::string first_line(const std::exception& e);

/// "1.4 GiB", "380 MiB": a size in MiB as a user reads it.
std::string describe_mib(double mib);

}  // namespace r3m
