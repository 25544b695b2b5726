// Iteration time and its stage breakdown (IterationLog::seconds, as counters
// in ms): target-mesh guidance (no CLIP) on icospheres, and CLIP guidance
// with ViT-B/32-shaped random weights on the candle at the defaults (5 views
// per set at 224 px) in fp32 and bf16, and the draft preset. The CLIP runs
// also report their FLOP floor: the matmul FLOPs of CLIP (15 images, forward
// + backward to the input) and the NSF (forward + backward at the mesh's
// vertex count) over the same run's matmul GFLOP/s in the same dtype, and
// the iteration's ratio to it. BM_RunMemory: resident and peak memory of
// 50- and 1000-iteration runs. BM_CheckpointRead: the CRC check and record
// reading of a checkpoint of the default NSF on a 10k-vertex icosphere, by
// Session::checkpoint_config (r3m's own archive reader) and, as the same-run
// baseline, by torch::serialize::InputArchive (torch::jit::load, the reader
// before issue 13). BM_FirstRemeshPassCandle: the stall of a default run's
// first remesh pass. BM_PassSafety: the pre-pass checkpoint and the pass's
// undo copy, against the iteration they guard; BM_MemoryCheck: the memory
// model's per-step check and a pass's cap. BM_RunPhasesClipCandle: the
// iteration before the first pass, the pass's and the one after, pinned.
#include <benchmark/benchmark.h>
#include <torch/serialize/input-archive.h>
#include <unistd.h>

#include <chrono>
#include <fstream>

#include "../clip/flop_count.h"
#include "../clip/random_vit.h"
#include "../common/process_counters.h"
#include "../common/temp_dir.h"
#include "r3m/clip/clip.h"
#include "r3m/core/memory.h"
#include "r3m/core/runtime.h"
#include "r3m/core/zip_check.h"
#include "r3m/eval/coarsen.h"
#include "r3m/guidance/clip_guidance.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/primitives.h"
#include "r3m/render/views.h"
#include "r3m/stylize/memory_model.h"
#include "r3m/stylize/session.h"

namespace {

const std::string kData = R3M_SHARED_DATA;

// Mean ms per stage, and the mean iteration in seconds, after three untimed
// steps: a run's 1500 iterations are warm, its first few are not (they
// fault in the heap as its layout settles, ~400k faults at 67k vertices).
// `faults`: minor page faults per timed iteration.
double run_iterations(benchmark::State& state, r3m::Session& session) {
  session.set_snapshot_fields(false);  // as the CLI does
  for (int warm_up = 0; warm_up < 3; ++warm_up) session.step();
  std::map<std::string, double> total;
  double iteration_seconds = 0;
  const long faults_before = r3m::testing::minor_faults();
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    for (const auto& [stage, s] : session.step().seconds) total[stage] += s;
    iteration_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["faults"] = static_cast<double>(r3m::testing::minor_faults() - faults_before) / n;
  for (const auto& [stage, s] : total) state.counters[stage + "_ms"] = 1e3 * s / n;
  return iteration_seconds / n;
}

void BM_IterationTargetGuidance(benchmark::State& state) {
  r3m::tune_allocator();  // as the CLI and the viewer do
  r3m::set_compute_threads(0);
  r3m::StylizeConfig c;
  c.iterations = 100000;
  c.render_size = state.range(1);
  r3m::Session session(r3m::make_icosphere(static_cast<int>(state.range(0))), c,
                       std::make_unique<r3m::TargetMeshGuidance>(r3m::make_cube()));
  run_iterations(state, session);
}
BENCHMARK(BM_IterationTargetGuidance)->Args({3, 64})->Args({5, 224})->Unit(benchmark::kMillisecond)->Iterations(5);

// A default run's first remesh pass on the candle (16,960 vertices to about
// 60k: the red-green split, the surface continuation's NSF queries, the new
// base's tensors and NSF query), alone: remesh_every = 1 puts it in step 1.
// Target guidance, so no CLIP weights are needed; the pass does not use them.
void BM_FirstRemeshPassCandle(benchmark::State& state) {
  r3m::tune_allocator();  // as the CLI and the viewer do
  r3m::set_compute_threads(0);
  r3m::StylizeConfig c;
  c.precision = state.range(0) ? r3m::Precision::BFloat16 : r3m::Precision::Float32;
  c.remesh_every = 1;
  const r3m::Mesh candle = r3m::load_mesh(kData + "/meshes/candle.obj").mesh;
  double pass_seconds = 0, vertices = 0;
  for (auto _ : state) {
    state.PauseTiming();
    r3m::Session session(candle, c, std::make_unique<r3m::TargetMeshGuidance>(candle));
    session.set_snapshot_fields(false);
    state.ResumeTiming();
    const r3m::IterationLog log = session.step();
    pass_seconds += log.seconds.at("remesh");
    vertices = static_cast<double>(log.vertices);
  }
  state.counters["remesh_ms"] = 1e3 * pass_seconds / static_cast<double>(state.iterations());
  state.counters["vertices"] = vertices;
  state.SetLabel(state.range(0) ? "bf16" : "fp32");
}
BENCHMARK(BM_FirstRemeshPassCandle)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(3);

// What issue 37's safety adds to a run, beside the iteration it guards (same
// run, target guidance, candle at 16,960 vertices): the checkpoint written
// before every remesh pass (checkpoint_ms, once per remesh_every = 10
// iterations) and the copy of the base mesh a pass keeps to undo itself
// (copy_ms, at the 1:4 subdivision's 67,824 vertices, also once per pass).
void BM_PassSafety(benchmark::State& state) {
  r3m::tune_allocator();
  r3m::set_compute_threads(0);
  const r3m::Mesh candle = r3m::load_mesh(kData + "/meshes/candle.obj").mesh;
  const r3m::Mesh subdivided = r3m::subdivide_midpoint(candle);
  r3m::StylizeConfig c;
  c.remesh = false;
  r3m::Session session(candle, c, std::make_unique<r3m::TargetMeshGuidance>(candle));
  session.set_snapshot_fields(false);
  for (int warm_up = 0; warm_up < 2; ++warm_up) session.step();
  const r3m::testing::TempDir dir;
  double step_s = 0, checkpoint_s = 0, copy_s = 0;
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    auto t = Clock::now();
    session.step();
    step_s += std::chrono::duration<double>(Clock::now() - t).count();
    t = Clock::now();
    session.save_checkpoint(dir / "checkpoint.pt");
    checkpoint_s += std::chrono::duration<double>(Clock::now() - t).count();
    t = Clock::now();
    const r3m::Mesh copy = subdivided;
    benchmark::DoNotOptimize(copy.n_vertices());
    copy_s += std::chrono::duration<double>(Clock::now() - t).count();
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["iteration_ms"] = 1e3 * step_s / n;
  state.counters["checkpoint_ms"] = 1e3 * checkpoint_s / n;
  state.counters["copy_ms"] = 1e3 * copy_s / n;
  // Per iteration of a default run: both once every 10 iterations.
  state.counters["share_per_iteration"] = (checkpoint_s + copy_s) / 10.0 / step_s;
}
BENCHMARK(BM_PassSafety)->Unit(benchmark::kMillisecond)->Iterations(5);

// The memory check every step makes (two projections: the shape now and
// the one last run) and a pass's cap, against the same run's BM_PassSafety
// iteration: the model is refitted from its table on each call.
void BM_MemoryCheck(benchmark::State& state) {
  const r3m::RunShape shape{67824, 15, 224, r3m::Precision::BFloat16, 460800, 87293952};
  const r3m::MemoryRoom room = r3m::memory_room();
  for (auto _ : state) {
    benchmark::DoNotOptimize(r3m::projected_iteration_memory(shape).resident);
    benchmark::DoNotOptimize(r3m::projected_iteration_memory(shape).resident);
    if (state.range(0)) benchmark::DoNotOptimize(r3m::vertices_that_fit(shape, room));
  }
  state.SetLabel(state.range(0) ? "two projections + cap" : "two projections");
}
BENCHMARK(BM_MemoryCheck)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

const std::filesystem::path& checkpoint_file() {
  static const r3m::testing::TempDir dir;
  static const std::filesystem::path path = [] {
    r3m::StylizeConfig c;
    c.render_size = 64;
    r3m::Session session(r3m::make_icosphere(5), c, std::make_unique<r3m::TargetMeshGuidance>(r3m::make_cube()));
    session.step();
    session.save_checkpoint(dir / "checkpoint.pt");
    return dir / "checkpoint.pt";
  }();
  return path;
}

void BM_CheckpointRead(benchmark::State& state) {
  r3m::set_compute_threads(0);
  const bool jit = state.range(0) == 1;
  checkpoint_file();  // written before the clock runs
  for (auto _ : state) {
    if (jit) {
      r3m::verify_zip_archive(checkpoint_file());
      torch::serialize::InputArchive archive;
      archive.load_from(checkpoint_file().string());
      benchmark::DoNotOptimize(archive.keys().size());
    } else {
      benchmark::DoNotOptimize(r3m::Session::checkpoint_config(checkpoint_file()).iterations);
    }
  }
  state.SetLabel(jit ? "libtorch InputArchive (baseline)" : "r3m reader");
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(checkpoint_file())) / 1e6;
}
BENCHMARK(BM_CheckpointRead)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(20)->UseRealTime();

// Seconds of the matmul FLOPs of one iteration at the same run's throughput.
double flop_floor_seconds(const r3m::clip::ClipHParams& h, const r3m::StylizeConfig& c, std::size_t vertices,
                          r3m::Precision precision) {
  const double images = 3.0 * static_cast<double>(r3m::front_view_options(c).n_views);
  const double flops = images * r3m::testing::clip_image_flops(h) +
                       static_cast<double>(vertices) * r3m::testing::nsf_vertex_flops(c.nsf);
  return flops /
         (1e9 * r3m::testing::matmul_gflops(precision == r3m::Precision::BFloat16 ? at::kBFloat16 : at::kFloat));
}

// CLIP with ViT-B/32's shapes and random weights, and the real vocabulary.
r3m::clip::Clip vit_b32_shaped_clip(r3m::Precision precision) {
  r3m::clip::ClipOptions options;
  options.precision = precision;
  return r3m::clip::Clip(r3m::clip::Tokenizer::load(kData + "/clip/bpe_simple_vocab_16e6.txt.gz"),
                         r3m::clip::ClipModel::from_state_dict(r3m::testing::vit_b32_weights(), options));
}

// range(0): 0 fp32, 1 bf16; range(1): 1 = draft preset; range(2): 1 = the
// candle subdivided 1:4 (67,824 vertices), about where a default run's
// first remesh pass takes it, and where it spends nearly all its iterations.
void BM_IterationClipCandle(benchmark::State& state) {
  r3m::tune_allocator();  // as the CLI and the viewer do
  r3m::set_compute_threads(0);
  const r3m::Precision precision = state.range(0) ? r3m::Precision::BFloat16 : r3m::Precision::Float32;
  const r3m::clip::Clip model = vit_b32_shaped_clip(precision);
  r3m::StylizeConfig c;
  c.iterations = 100000;
  c.precision = precision;
  c.draft = state.range(1) != 0;
  r3m::Mesh candle = r3m::load_mesh(kData + "/meshes/candle.obj").mesh;
  if (state.range(2) != 0) candle = r3m::subdivide_midpoint(candle);
  r3m::Session session(std::move(candle), c, r3m::ClipGuidance::from_text(model, "a candle made of colorful crochet"));
  const double iteration = run_iterations(state, session);
  const double floor = flop_floor_seconds(model.model().hparams(), c, session.snapshot()->ids.size(0), precision);
  state.counters["floor_ms"] = 1e3 * floor;
  state.counters["x_floor"] = iteration / floor;
  std::string label = state.range(0) ? "bf16" : "fp32";
  if (c.draft) label += " draft";
  state.SetLabel(state.range(2) ? label + " subdivided" : label);
}
BENCHMARK(BM_IterationClipCandle)
    ->Args({0, 0, 0})
    ->Args({1, 0, 0})
    ->Args({0, 1, 0})
    ->Args({1, 1, 0})
    ->Args({1, 0, 1})
    ->Args({0, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// A run's three phases with the budget pinned (the whole budget in the
// first pass, red-green, no activity gating: the previous defaults, where
// issue 36 measures per-vertex cost): the
// iterations before the first remesh pass (2-9, at the candle's 16,960
// vertices), the pass's iteration (10), and the iterations after it (11-13,
// at about 67k). Each with its FLOP floor and x_floor, and the projected
// time of a whole default-length run (1500 iterations) from the three.
// range(0): 0 fp32, 1 bf16. One benchmark iteration is one such run.
void BM_RunPhasesClipCandle(benchmark::State& state) {
  r3m::tune_allocator();  // as the CLI and the viewer do
  r3m::set_compute_threads(0);
  const r3m::Precision precision = state.range(0) ? r3m::Precision::BFloat16 : r3m::Precision::Float32;
  const r3m::clip::Clip model = vit_b32_shaped_clip(precision);
  r3m::StylizeConfig c;
  c.precision = precision;
  c.remesh_options.budget_factor = 3.95f;
  c.remesh_options.growth_per_pass = 4;
  c.remesh_options.red_green = true;
  c.remesh_options.sizing.activity_exponent = 0;  // and no push gating: the whole budget at iteration 10
  c.remesh_options.sizing.persistence_min = 0;
  const r3m::Mesh candle = r3m::load_mesh(kData + "/meshes/candle.obj").mesh;
  double before = 0, pass = 0, after = 0, before_v = 0, after_v = 0;
  for (auto _ : state) {
    r3m::Session session(candle, c, r3m::ClipGuidance::from_text(model, "a candle made of colorful crochet"));
    session.set_snapshot_fields(false);
    session.step();  // iteration 1 faults the heap in
    auto timed = [&] {
      const auto start = std::chrono::steady_clock::now();
      session.step();
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    before_v = static_cast<double>(session.snapshot()->ids.size(0));
    for (int i = 2; i < c.remesh_every; ++i) before += timed() / (c.remesh_every - 2);
    pass += timed();
    after_v = static_cast<double>(session.snapshot()->ids.size(0));
    for (int i = 0; i < 3; ++i) after += timed() / 3;
  }
  const auto runs = static_cast<double>(state.iterations());
  before /= runs, pass /= runs, after /= runs;
  const auto& h = model.model().hparams();
  const double floor_before = flop_floor_seconds(h, c, static_cast<std::size_t>(before_v), precision);
  const double floor_after = flop_floor_seconds(h, c, static_cast<std::size_t>(after_v), precision);
  state.counters["before_ms"] = 1e3 * before;
  state.counters["before_x_floor"] = before / floor_before;
  state.counters["pass_ms"] = 1e3 * pass;
  state.counters["pass_x_after"] = pass / after;
  state.counters["after_ms"] = 1e3 * after;
  state.counters["after_x_floor"] = after / floor_after;
  state.counters["after_x_before"] = after / before;
  state.counters["vertices_after"] = after_v;
  const double first_pass = static_cast<double>(c.remesh_every);
  state.counters["run_1500_s"] = (first_pass - 1) * before + pass + (1500 - first_pass) * after;
  state.SetLabel(state.range(0) ? "bf16" : "fp32");
}
BENCHMARK(BM_RunPhasesClipCandle)->Arg(1)->Arg(0)->Unit(benchmark::kSecond)->Iterations(1);

// MiB resident now.
double resident_mib() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// range(0) iterations of a small remeshing run (icosphere, target guidance,
// 2 views at 64 px, a snapshot published every iteration as the viewer sees
// them). Issue 13 asks the 1000-iteration run to stay within a stated bound
// of the 50-iteration one: the counters give the memory the run added
// (grow_MiB, resident after the run minus before) and the process's peak;
// run 50 first, so peak_MiB of the 1000 row is what the longer run added on
// top. The bound (docs/stylize.md): the 1000 row's peak within 1.1x of the
// 50 row's (measured 210 vs 196 MiB, with the mesh grown 387 -> 634 vertices).
void BM_RunMemory(benchmark::State& state) {
  r3m::set_compute_threads(1);
  r3m::StylizeConfig c;
  c.iterations = state.range(0);
  c.render_size = 64;
  c.n_views = 2;
  for (auto _ : state) {
    const double before = resident_mib();
    r3m::Session session(r3m::make_icosphere(2), c, std::make_unique<r3m::TargetMeshGuidance>(r3m::make_cube()));
    for (int64_t i = 0; i < c.iterations; ++i) session.step();
    benchmark::DoNotOptimize(session.snapshot());
    state.counters["grow_MiB"] = resident_mib() - before;
    state.counters["peak_MiB"] = r3m::testing::peak_mib();
    state.counters["vertices"] = static_cast<double>(session.snapshot()->ids.size(0));
  }
}
BENCHMARK(BM_RunMemory)->Arg(50)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
