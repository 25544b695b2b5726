#pragma once
/// Process-level compute settings: libtorch's thread count and a check that
/// libtorch runs on a fast BLAS.
#include <optional>
#include <string>

namespace r3m {

/// Number of hardware threads (at least 1).
int hardware_threads();

/// Sets libtorch's intra-op thread count; 0 means all hardware threads.
/// libtorch defaults to 1 thread on Debian's build, so callers set this once.
void set_compute_threads(int threads);

/// Measured throughput of a 512 x 512 fp32 matmul (best of a few runs), GFLOP/s.
double measure_matmul_gflops();

/// Path of the libblas.so mapped into this process ("" when none is).
std::string loaded_blas_library();

/// A warning with the fix when libtorch uses the reference BLAS: the mapped
/// libblas is Debian's reference one, or it is not OpenBLAS and a matmul runs
/// slower than `min_gflops`. nullopt when the BLAS is OpenBLAS or fast enough.
std::optional<std::string> slow_blas_warning(double min_gflops = 10.0);

/// Tunes glibc's allocator for many image-sized tensors per iteration: its
/// defaults return them to the OS each time and page-fault them back in
/// (a large render's forward and backward slow down markedly; docs/measurements.md),
/// and it maps blocks above 32 MB (its ceiling) afresh each time, so none
/// are mmapped. Executables call it first thing in main().
void tune_allocator();

}  // namespace r3m
