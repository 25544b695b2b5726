// CLIP image encoder throughput: ViT-B/32 shapes (random weights made here),
// batch 15 at 224 x 224, forward + backward to the input, fp32 and bf16,
// next to the matmul throughput measured in the same run.
#include <ATen/ATen.h>
#include <benchmark/benchmark.h>

#include "r3m/clip/model.h"
#include "r3m/core/runtime.h"
#include "random_vit.h"

namespace {

using r3m::clip::ClipModel;
using r3m::clip::StateDict;

constexpr int64_t kBatch = 15, kRes = 224, kPatch = 32, kWidth = 768, kLayers = 12, kEmbed = 512;
constexpr int64_t kTokens = (kRes / kPatch) * (kRes / kPatch) + 1;

// Matmul FLOPs of one forward pass; the input-only backward does about the
// same again (one matmul per linear layer, two per attention product).
double forward_flops() {
  const double rows = static_cast<double>(kBatch * kTokens), w = kWidth;
  const double per_layer = 2 * rows * w * (3 * w + w + 8 * w) + 2 * 2 * kBatch * kTokens * kTokens * w;
  const double conv = 2.0 * kBatch * (kTokens - 1) * kWidth * 3 * kPatch * kPatch;
  return conv + kLayers * per_layer + 2.0 * kBatch * kWidth * kEmbed;
}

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
  r3m::set_compute_threads(0);
  const auto precision = state.range(0) == 0 ? r3m::clip::Precision::Float32 : r3m::clip::Precision::BFloat16;
  const ClipModel& m = model(precision);
  const at::Tensor images = fixed_images();
  at::Tensor embedding;
  for (auto _ : state) {
    const at::Tensor x = images.clone().requires_grad_(true);
    embedding = m.encode_image(x);
    embedding.sum().backward();
    benchmark::DoNotOptimize(x.grad().data_ptr());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2 * forward_flops(), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["matmul_GFLOP/s"] = r3m::measure_matmul_gflops();
  if (precision == r3m::clip::Precision::BFloat16) {
    const at::Tensor reference = model(r3m::clip::Precision::Float32).encode_image(images).detach();
    state.counters["min_cos_vs_fp32"] =
        at::cosine_similarity(embedding.detach().to(at::kDouble), reference.to(at::kDouble), 1).min().item<double>();
  }
}
BENCHMARK(BM_ImageEncoderForwardBackward)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// The matmul shape that dominates the encoder: [750,768] x [768,3072].
void BM_Matmul(benchmark::State& state) {
  r3m::set_compute_threads(0);
  const auto dtype = state.range(0) == 0 ? at::kFloat : at::kBFloat16;
  const at::Tensor a = at::randn({kBatch * kTokens, kWidth}).to(dtype);
  const at::Tensor b = at::randn({kWidth, 4 * kWidth}).to(dtype);
  for (auto _ : state) benchmark::DoNotOptimize(at::matmul(a, b).data_ptr());
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * kBatch * kTokens * kWidth * 4 * kWidth,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Matmul)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();

}  // namespace
