#include "r3m/core/runtime.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>

#include "r3m/core/errors.h"

namespace r3m {

int hardware_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

void set_compute_threads(int threads) {
  if (threads < 0) throw ConfigError("threads must be >= 0 (0 = all cores), got " + std::to_string(threads));
  at::set_num_threads(threads == 0 ? hardware_threads() : threads);
}

double measure_matmul_gflops() {
  constexpr int64_t n = 512;
  const at::Tensor a = at::rand({n, n});
  const at::Tensor b = at::rand({n, n});
  at::Tensor c = at::mm(a, b);  // warm-up: thread pool and BLAS initialisation
  double best_seconds = 1e9;
  for (int run = 0; run < 3; ++run) {
    const auto start = std::chrono::steady_clock::now();
    at::mm_out(c, a, b);
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    best_seconds = std::min(best_seconds, took.count());
  }
  return 2.0 * n * n * n / best_seconds / 1e9;
}

std::string loaded_blas_library() {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    if (path.find("libblas.so") != std::string::npos) return path;
  }
  return {};
}

std::optional<std::string> slow_blas_warning(double min_gflops) {
  // libtorch calls whatever libblas.so.3 the alternatives system resolved; an
  // OpenBLAS path settles it without timing, which a busy machine distorts.
  const std::string library = loaded_blas_library();
  if (library.find("openblas") != std::string::npos) return std::nullopt;
  const double gflops = measure_matmul_gflops();
  if (gflops >= min_gflops && library.find("/blas/") == std::string::npos) return std::nullopt;
  return "libtorch matmul runs at " + std::to_string(static_cast<int>(gflops)) + " GFLOP/s on " +
         (library.empty() ? std::string("an unknown BLAS") : library) +
         ", the slow reference BLAS; install OpenBLAS (apt-get install libopenblas0-openmp) for a 30x speed-up";
}

void tune_allocator() {
  // 32 MB is glibc's ceiling for the mmap threshold on 64-bit, and a [n, 256]
  // fp32 activation passes it at 33k vertices: a default run remeshed to 4x
  // its input faulted such blocks in afresh every iteration, and the kernel
  // time showed in every iteration. No mmap at all keeps them in the heap.
  // And no trimming: on a remeshed run one NSF forward alone frees more than
  // 1 GB at the heap's top, and a trim there faulted it back in, slower than
  // the forward itself. The heap keeps
  // the run's peak, which every iteration reaches again anyway.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, -1);  // -1: never trim (mallopt(3))
  mallopt(M_TOP_PAD, 256 << 20);
}

}  // namespace r3m
