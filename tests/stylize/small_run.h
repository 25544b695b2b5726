#pragma once
// A stylization config small enough for a test run: the defaults (remeshing
// options untouched) on a small style field and three 96 px views per set.
#include <cstdint>

#include "r3m/stylize/config.h"

namespace r3m::testing {

inline StylizeConfig small_run_config(int64_t iterations) {
  StylizeConfig c;
  c.iterations = iterations;
  c.n_views = 3;
  c.render_size = 96;
  c.nsf.width = 64;
  c.nsf.fourier_features = 64;
  c.precision = Precision::Float32;  // the same run on every CPU (bf16 only where it is native)
  return c;
}

}  // namespace r3m::testing
