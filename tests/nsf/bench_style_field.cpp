// NSF forward + backward at the Text2Mesh defaults; the baseline is one
// [n,256]x[256,256] matmul, the network's unit of work (it has ~11 of them).
// Vertex counts: 16,960 is the candle, 67,824 its 1:4 subdivision (where a
// default run's first remesh pass takes it); the forward-only case counts
// minor page faults per call, which should be 0 once the heap is warm.
#include <benchmark/benchmark.h>

#include <torch/torch.h>

#include "../common/process_counters.h"
#include "r3m/core/runtime.h"
#include "r3m/nsf/style_field.h"

namespace {

r3m::NsfOptions with_precision(int64_t bf16) {
  r3m::NsfOptions options;
  options.precision = bf16 != 0 ? r3m::Precision::BFloat16 : r3m::Precision::Float32;
  return options;
}

void BM_MatmulBaseline(benchmark::State& state) {
  r3m::tune_allocator();  // as every executable does: without it page faults on fresh 10-50 MB tensors dominate
  r3m::set_compute_threads(static_cast<int>(state.range(1)));
  const at::Tensor a = at::rand({state.range(0), 256}), b = at::rand({256, 256});
  for (auto _ : state) benchmark::DoNotOptimize(at::mm(a, b).data_ptr());
}
BENCHMARK(BM_MatmulBaseline)
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Args({50000, 2})
    ->Args({67824, 2})
    ->Unit(benchmark::kMillisecond);

// Args: vertices, threads, bf16.
void BM_NsfForwardBackward(benchmark::State& state) {
  r3m::tune_allocator();
  r3m::set_compute_threads(static_cast<int>(state.range(1)));
  const r3m::NeuralStyleField nsf(with_precision(state.range(2)));
  const at::Tensor points = at::rand({state.range(0), 3}) - 0.5;
  for (auto _ : state) {
    const r3m::StyleSample s = nsf.forward(points, 100, 1500);
    (s.colors.sum() + s.displacements.sum()).backward();
  }
}
BENCHMARK(BM_NsfForwardBackward)
    ->Args({10000, 1, 0})
    ->Args({10000, 2, 0})
    ->Args({50000, 2, 0})
    ->Args({16960, 2, 1})
    ->Args({67824, 2, 1})
    ->Unit(benchmark::kMillisecond);

// Args: vertices, bf16. Two threads, as the CLI runs.
void BM_NsfForward(benchmark::State& state) {
  r3m::tune_allocator();
  r3m::set_compute_threads(2);
  const r3m::NeuralStyleField nsf(with_precision(state.range(1)));
  const at::Tensor points = at::rand({state.range(0), 3}) - 0.5;
  benchmark::DoNotOptimize(nsf.forward(points, 100, 1500).colors.data_ptr());  // warm the heap
  const long faults_before = r3m::testing::minor_faults();
  for (auto _ : state) benchmark::DoNotOptimize(nsf.forward(points, 100, 1500).colors.data_ptr());
  state.counters["faults"] =
      static_cast<double>(r3m::testing::minor_faults() - faults_before) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_NsfForward)
    ->Args({16960, 0})
    ->Args({67824, 0})
    ->Args({16960, 1})
    ->Args({67824, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
