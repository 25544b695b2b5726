// Iteration time and its stage breakdown (IterationLog::seconds, as counters
// in ms): target-mesh guidance (no CLIP) on icospheres, and CLIP guidance
// with ViT-B/32-shaped random weights on the candle at the defaults (5 views
// per set at 224 px), fp32 and bf16.
#include <benchmark/benchmark.h>

#include "../clip/random_vit.h"
#include "r3m/clip/clip.h"
#include "r3m/core/runtime.h"
#include "r3m/guidance/clip_guidance.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/primitives.h"
#include "r3m/stylize/session.h"

namespace {

const std::string kData = R3M_SHARED_DATA;

void run_iterations(benchmark::State& state, r3m::Session& session) {
  std::map<std::string, double> total;
  for (auto _ : state) {
    for (const auto& [stage, s] : session.step().seconds) total[stage] += s;
  }
  for (const auto& [stage, s] : total) state.counters[stage + "_ms"] = 1e3 * s / static_cast<double>(state.iterations());
}

void BM_IterationTargetGuidance(benchmark::State& state) {
  r3m::set_compute_threads(0);
  r3m::StylizeConfig c;
  c.iterations = 100000;
  c.render_size = state.range(1);
  r3m::Session session(r3m::make_icosphere(static_cast<int>(state.range(0))), c,
                       std::make_unique<r3m::TargetMeshGuidance>(r3m::make_cube()));
  run_iterations(state, session);
}
BENCHMARK(BM_IterationTargetGuidance)->Args({3, 64})->Args({5, 224})->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_IterationClipCandle(benchmark::State& state) {
  r3m::set_compute_threads(0);
  r3m::clip::ClipOptions options;
  options.precision = state.range(0) ? r3m::clip::Precision::BFloat16 : r3m::clip::Precision::Float32;
  const r3m::clip::Clip model(r3m::clip::Tokenizer::load(kData + "/clip/bpe_simple_vocab_16e6.txt.gz"),
                              r3m::clip::ClipModel::from_state_dict(r3m::testing::vit_b32_weights(), options));
  r3m::StylizeConfig c;
  c.iterations = 100000;
  r3m::Session session(r3m::load_mesh(kData + "/meshes/candle.obj").mesh, c,
                       r3m::ClipGuidance::from_text(model, "a candle made of colorful crochet"));
  run_iterations(state, session);
  state.SetLabel(state.range(0) ? "bf16" : "fp32");
}
BENCHMARK(BM_IterationClipCandle)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
