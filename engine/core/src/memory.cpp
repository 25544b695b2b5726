#include "r3m/core/memory.h"

#include <c10/util/Exception.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <new>
#include <regex>
#include <sstream>

namespace r3m {
namespace {

constexpr double kUnbounded = std::numeric_limits<double>::max();

// "VmRSS:	  12345 kB" -> MiB, from a /proc-style "key: value kB" file.
double kib_field(const std::string& text, const std::string& key) {
  const auto at = text.find("\n" + key + ":");
  if (at == std::string::npos) return 0;
  return std::strtod(text.c_str() + at + key.size() + 2, nullptr) / 1024.0;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return "\n" + s.str();
}

// The cgroup v2 file's number in MiB; kUnbounded for "max" or no file.
double cgroup_mib(const std::string& file) {
  std::ifstream in("/sys/fs/cgroup/" + file);
  std::string value;
  if (!(in >> value) || value == "max") return kUnbounded;
  return std::strtod(value.c_str(), nullptr) / (1024.0 * 1024.0);
}

}  // namespace

MemoryUse memory_use() {
  const std::string status = read_all("/proc/self/status");
  return {kib_field(status, "VmRSS"), kib_field(status, "VmHWM"), kib_field(status, "VmSize"),
          kib_field(status, "VmPeak")};
}

MemoryRoom memory_room() {
  MemoryRoom room;
  const double available = kib_field(read_all("/proc/meminfo"), "MemAvailable");
  room.resident = available > 0 ? available : kUnbounded;
  const double cgroup_max = cgroup_mib("memory.max");
  if (cgroup_max != kUnbounded) {
    const double cgroup_room = std::max(0.0, cgroup_max - std::min(cgroup_max, cgroup_mib("memory.current")));
    if (cgroup_room < room.resident) {
      room.resident = cgroup_room;
      room.resident_limit = "the cgroup's memory.max";
    }
  }
  rlimit limit{};
  room.address = kUnbounded;
  if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    room.address = std::max(0.0, static_cast<double>(limit.rlim_cur) / (1024.0 * 1024.0) - memory_use().address);
  }
  return room;
}

bool is_allocation_failure(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e)) return true;
  const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
  return c10_error && c10_error->what_without_backtrace() &&
         std::string(c10_error->what_without_backtrace()).find("can't allocate memory") != std::string::npos;
}

std::int64_t failed_allocation_bytes(const std::exception& e) {
  static const std::regex tried("tried to allocate ([0-9]+) bytes");
  std::smatch match;
  const std::string message = first_line(e);
  return std::regex_search(message, match, tried) ? std::stoll(match[1]) : 0;
}

std::string first_line(const std::exception& e) {
  const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
  std::string message = c10_error ? c10_error->what_without_backtrace() : e.what();
  message = message.substr(0, message.find('\n'));
  return message;
}

std::string describe_mib(double mib) {
  char text[32];
  if (mib >= 1024) std::snprintf(text, sizeof text, "%.1f GiB", mib / 1024.0);
  else std::snprintf(text, sizeof text, "%.0f MiB", mib);
  return text;
}

}  // namespace r3m
