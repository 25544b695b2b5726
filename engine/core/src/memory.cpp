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

// A cgroup file's number in MiB; kUnbounded for "max", v1's "no limit"
// (2^63 less a page) or no file.
double cgroup_number_mib(const std::string& path) {
  std::ifstream in(path);
  std::string value;
  if (!(in >> value) || value == "max") return kUnbounded;
  const double mib = std::strtod(value.c_str(), nullptr) / (1024.0 * 1024.0);
  return mib > 1e12 ? kUnbounded : mib;
}

// The process's cgroup folder below `mount`, from the /proc/self/cgroup line
// of `controller` ("" for v2's "0::/path", "memory" for v1's), else the
// mount itself: inside a container the host's path is not mounted there.
std::string cgroup_folder(const std::string& mount, const std::string& controller) {
  std::ifstream in("/proc/self/cgroup");
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find(':'), second = line.find(':', first + 1);
    if (first == std::string::npos || second == std::string::npos) continue;
    if (line.substr(first + 1, second - first - 1) != controller) continue;
    const std::string folder = mount + line.substr(second + 1);
    if (std::ifstream(folder + "/cgroup.procs")) return folder;
  }
  return mount;
}

// Room under the cgroup's limit, MiB (kUnbounded without one): v2's
// memory.max less memory.current, else v1's limit_in_bytes less usage.
double cgroup_room_mib() {
  const std::string v2 = cgroup_folder("/sys/fs/cgroup", "");
  double limit = cgroup_number_mib(v2 + "/memory.max");
  double used = limit == kUnbounded ? 0 : cgroup_number_mib(v2 + "/memory.current");
  if (limit == kUnbounded) {
    const std::string v1 = cgroup_folder("/sys/fs/cgroup/memory", "memory");
    limit = cgroup_number_mib(v1 + "/memory.limit_in_bytes");
    used = limit == kUnbounded ? 0 : cgroup_number_mib(v1 + "/memory.usage_in_bytes");
  }
  if (limit == kUnbounded) return kUnbounded;
  return std::max(0.0, limit - std::min(limit, used == kUnbounded ? 0.0 : used));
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
  if (const double cgroup_room = cgroup_room_mib(); cgroup_room < room.resident) {
    room.resident = cgroup_room;
    room.resident_limit = "the cgroup's memory limit";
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
