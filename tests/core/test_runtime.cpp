// Compute set-up: thread count and the BLAS check.
#include <gtest/gtest.h>

#include <ATen/Parallel.h>

#include "r3m/core/errors.h"
#include "r3m/core/runtime.h"

namespace r3m {
namespace {

TEST(Runtime, ThreadCount) {
  set_compute_threads(1);
  EXPECT_EQ(at::get_num_threads(), 1);
  set_compute_threads(0);
  EXPECT_EQ(at::get_num_threads(), hardware_threads());
  EXPECT_THROW(set_compute_threads(-1), ConfigError);
}

TEST(Runtime, MatmulThroughputIsMeasured) {
  const double gflops = measure_matmul_gflops();
  EXPECT_GT(gflops, 0.1);
  EXPECT_LT(gflops, 1e5);
}

TEST(Runtime, InstalledBlasIsOpenBlasAndNoWarning) {
  // The install script installs libopenblas0-openmp; libtorch must pick it up.
  const std::string library = loaded_blas_library();
  EXPECT_NE(library.find("openblas"), std::string::npos) << "libtorch is on " << library;
  EXPECT_FALSE(slow_blas_warning().has_value());
}

}  // namespace
}  // namespace r3m
