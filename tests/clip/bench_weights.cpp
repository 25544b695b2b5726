// Cost of the integrity checks load_weights adds (issue 18): the CRC pass over
// the zip and the finite check, next to the TorchScript read itself, of the
// same ViT-B/32-sized archive, in one run. BM_ReadTorchScriptJitLoad is
// libtorch's torch::jit::load + named_parameters/named_buffers (what
// read_torchscript did before it read module pickles itself, issue 13): the
// same-run baseline of BM_ReadTorchScriptUnchecked.
#include <ATen/ATen.h>
#include <benchmark/benchmark.h>
#include <torch/script.h>

#include <cmath>

#include "../common/temp_dir.h"
#include "format_writers.h"
#include "r3m/clip/weights.h"
#include "r3m/core/runtime.h"
#include "r3m/core/zip_check.h"
#include "random_vit.h"

namespace {

// The visual tower of ViT-B/32 (~88M fp32 parameters), saved as TorchScript
// like OpenAI's ViT-B-32.pt, once per process.
const std::filesystem::path& archive() {
  static const r3m::testing::TempDir dir;
  static const std::filesystem::path path = [] {
    const auto p = dir / "vit-b32.pt";
    r3m::clip::test::write_torchscript(r3m::testing::vit_b32_weights(), p);
    return p;
  }();
  return path;
}

void BM_ReadTorchScriptUnchecked(benchmark::State& state) {
  r3m::set_compute_threads(0);
  archive();  // written before the clock runs
  for (auto _ : state) benchmark::DoNotOptimize(r3m::clip::read_torchscript(archive()).size());
}
BENCHMARK(BM_ReadTorchScriptUnchecked)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_ReadTorchScriptJitLoad(benchmark::State& state) {
  r3m::set_compute_threads(0);
  for (auto _ : state) {
    const torch::jit::Module module = torch::jit::load(archive().string(), torch::kCPU);
    r3m::clip::StateDict out;
    for (const auto& p : module.named_parameters()) out[p.name] = p.value.detach().contiguous();
    for (const auto& b : module.named_buffers()) out[b.name] = b.value.detach().contiguous();
    benchmark::DoNotOptimize(out.size());
  }
}
BENCHMARK(BM_ReadTorchScriptJitLoad)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_LoadWeightsChecked(benchmark::State& state) {
  r3m::set_compute_threads(0);
  for (auto _ : state) benchmark::DoNotOptimize(r3m::clip::load_weights(archive()).tensors.size());
}
BENCHMARK(BM_LoadWeightsChecked)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_VerifyZipCrc(benchmark::State& state) {
  uint64_t bytes = 0;
  for (auto _ : state) bytes = r3m::verify_zip_archive(archive()).bytes;
  state.counters["MB/s"] =
      benchmark::Counter(static_cast<double>(bytes) / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_VerifyZipCrc)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_FiniteCheck(benchmark::State& state) {
  r3m::set_compute_threads(0);
  const r3m::clip::StateDict w = r3m::clip::read_torchscript(archive());
  for (auto _ : state) {
    bool finite = true;
    for (const auto& [name, t] : w) finite = finite && at::isfinite(t).all().item<bool>();
    benchmark::DoNotOptimize(finite);
  }
}
BENCHMARK(BM_FiniteCheck)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

// What load_weights uses: min and max in one pass, no bool tensor.
void BM_FiniteCheckAminmax(benchmark::State& state) {
  r3m::set_compute_threads(0);
  const r3m::clip::StateDict w = r3m::clip::read_torchscript(archive());
  for (auto _ : state) {
    bool finite = true;
    for (const auto& [name, t] : w) {
      const auto [lo, hi] = at::aminmax(t);
      finite = finite && std::isfinite(lo.item<double>()) && std::isfinite(hi.item<double>());
    }
    benchmark::DoNotOptimize(finite);
  }
}
BENCHMARK(BM_FiniteCheckAminmax)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

}  // namespace
