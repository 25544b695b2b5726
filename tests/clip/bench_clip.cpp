// CLIP image encoder throughput: ViT-B/32 shapes (random weights made here),
// batch 15 at 224 x 224, forward + backward to the input, fp32 and bf16,
// as a fraction of the same dtype's matmul throughput measured in the same
// run (`of_matmul`: the target is >= 0.6).
#include <ATen/ATen.h>
#include <benchmark/benchmark.h>

#include <chrono>

#include "flop_count.h"
#include "r3m/clip/model.h"
#include "r3m/core/runtime.h"
#include "random_vit.h"

namespace {

using r3m::clip::ClipModel;
using r3m::clip::StateDict;

constexpr int64_t kBatch = 15, kRes = 224;

const ClipModel& model(r3m::clip::Precision precision) {
  static const StateDict weights = r3m::testing::vit_b32_weights();
  static const ClipModel fp32 = ClipModel::from_state_dict(weights, {r3m::clip::Precision::Float32});
  static const ClipModel bf16 = ClipModel::from_state_dict(weights, {r3m::clip::Precision::BFloat16});
  return precision == r3m::clip::Precision::Float32 ? fp32 : bf16;
}

at::Tensor fixed_images() {
  at::manual_seed(1);
  return at::randn({kBatch, 3, kRes, kRes});
}

void BM_ImageEncoderForwardBackward(benchmark::State& state) {
  r3m::tune_allocator();  // as the CLI and the viewer do
  r3m::set_compute_threads(0);
  const auto precision = state.range(0) == 0 ? r3m::clip::Precision::Float32 : r3m::clip::Precision::BFloat16;
  const ClipModel& m = model(precision);
  const at::Tensor images = fixed_images();
  const double flops = kBatch * r3m::testing::clip_image_flops(m.hparams());
  at::Tensor embedding;
  double best = 1e9;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const at::Tensor x = images.clone().requires_grad_(true);
    embedding = m.encode_image(x);
    embedding.sum().backward();
    benchmark::DoNotOptimize(x.grad().data_ptr());
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double matmul =
      r3m::testing::matmul_gflops(precision == r3m::clip::Precision::Float32 ? at::kFloat : at::kBFloat16);
  state.counters["GFLOP/s"] = benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["best_GFLOP/s"] = flops / best / 1e9;
  state.counters["matmul_GFLOP/s"] = matmul;
  state.counters["of_matmul"] = flops / best / 1e9 / matmul;  // best iteration vs best matmul
  if (precision == r3m::clip::Precision::BFloat16) {
    const at::Tensor reference = model(r3m::clip::Precision::Float32).encode_image(images).detach();
    state.counters["min_cos_vs_fp32"] =
        at::cosine_similarity(embedding.detach().to(at::kDouble), reference.to(at::kDouble), 1).min().item<double>();
  }
  state.SetLabel(precision == r3m::clip::Precision::Float32 ? "fp32" : "bf16");
}
BENCHMARK(BM_ImageEncoderForwardBackward)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(4)->UseRealTime();

// The matmul shape that dominates the encoder: [750,768] x [768,3072].
void BM_Matmul(benchmark::State& state) {
  r3m::tune_allocator();  // as the CLI and the viewer do
  r3m::set_compute_threads(0);
  const auto dtype = state.range(0) == 0 ? at::kFloat : at::kBFloat16;
  const at::Tensor a = at::randn({750, 768}).to(dtype);
  const at::Tensor b = at::randn({768, 3072}).to(dtype);
  for (auto _ : state) benchmark::DoNotOptimize(at::matmul(a, b).data_ptr());
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * 750 * 768 * 3072, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Matmul)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();

}  // namespace
