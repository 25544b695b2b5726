// NSF forward + backward at the Text2Mesh defaults; the baseline is one
// [n,256]x[256,256] matmul, the network's unit of work (it has ~11 of them).
#include <benchmark/benchmark.h>

#include <torch/torch.h>

#include "r3m/core/runtime.h"
#include "r3m/nsf/style_field.h"

namespace {

void BM_MatmulBaseline(benchmark::State& state) {
  r3m::tune_allocator();  // as every executable does: without it page faults on fresh 10-50 MB tensors dominate
  r3m::set_compute_threads(static_cast<int>(state.range(1)));
  const at::Tensor a = at::rand({state.range(0), 256}), b = at::rand({256, 256});
  for (auto _ : state) benchmark::DoNotOptimize(at::mm(a, b).data_ptr());
}
BENCHMARK(BM_MatmulBaseline)->Args({10000, 1})->Args({10000, 2})->Args({50000, 2})->Unit(benchmark::kMillisecond);

void BM_NsfForwardBackward(benchmark::State& state) {
  r3m::tune_allocator();
  r3m::set_compute_threads(static_cast<int>(state.range(1)));
  const r3m::NeuralStyleField nsf;
  const at::Tensor points = at::rand({state.range(0), 3}) - 0.5;
  for (auto _ : state) {
    const r3m::StyleSample s = nsf.forward(points, 100, 1500);
    (s.colors.sum() + s.displacements.sum()).backward();
  }
}
BENCHMARK(BM_NsfForwardBackward)->Args({10000, 1})->Args({10000, 2})->Args({50000, 2})->Unit(benchmark::kMillisecond);

}  // namespace
