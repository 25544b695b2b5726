// The CLIP augmentations of one set of a default iteration (5 views at
// 224 px), forward + backward to the renders: warp_homography (one pass each
// way) against the same run's baseline, ATen's grid_sample composite it
// replaced (tests/stylize/warp_reference.h), on the same homographies.
#include <benchmark/benchmark.h>

#include <torch/torch.h>

#include "r3m/core/runtime.h"
#include "r3m/guidance/augment.h"
#include "warp_reference.h"

namespace {

constexpr int64_t kViews = 5, kRes = 224;

// A fixed perspective per view (scale, shear, a shift of 9-12 px and a
// projective term), so every view samples from outside the image on two
// borders, as the random perspective's do.
at::Tensor perspective_homographies() {
  std::vector<at::Tensor> hs;
  for (int64_t v = 0; v < kViews; ++v) {
    const double t = 0.02 * static_cast<double>(v);
    hs.push_back(at::tensor({1.1 + t, 0.05, -12.0, -0.04, 0.95 - t, 9.0, 1e-3, -8e-4, 1.0}, at::kDouble).view({3, 3}));
  }
  return at::stack(hs);
}

// range(0): 0 = warp_homography, 1 = the grid_sample composite (baseline).
void BM_WarpForwardBackward(benchmark::State& state) {
  r3m::tune_allocator();  // as the CLI and the viewer do
  r3m::set_compute_threads(0);
  at::manual_seed(0);
  const at::Tensor renders = at::rand({kViews, 3, kRes, kRes});
  const at::Tensor upstream = at::randn({kViews, 3, kRes, kRes});
  const at::Tensor homographies = perspective_homographies();
  const bool composite = state.range(0) == 1;
  for (auto _ : state) {
    const at::Tensor x = renders.detach().requires_grad_(true);
    const at::Tensor warped =
        composite ? r3m::testing::grid_sample_warp(x, r3m::testing::homography_grid(homographies, kRes, kRes), 1.0)
                  : r3m::warp_homography(x, homographies, 1.0);
    warped.backward(upstream);
    benchmark::DoNotOptimize(x.grad().data_ptr());
  }
  state.SetLabel(composite ? "grid_sample composite (baseline)" : "warp_homography");
}
BENCHMARK(BM_WarpForwardBackward)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();

}  // namespace
