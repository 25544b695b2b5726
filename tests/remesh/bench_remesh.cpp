// One remesh pass at ~10k / ~41k / ~164k vertices (icosphere levels 5-7),
// with a styled cap covering 0 %, 5 %, 15 % or 30 % of the surface, and the
// Mesh <-> tensor conversions that surround a pass in the optimization loop;
// bisection against red-green splits; the sizing field alone, absolute and
// input-relative; the push a run observes every iteration and reads every pass.
#include <ATen/ATen.h>
#include <benchmark/benchmark.h>

#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/remesh/remesh.h"
#include "r3m/remesh/remesh_state.h"
#include "remesh_test_util.h"

namespace r3m {
namespace {

// The cap y > 0.5 - fraction covers `fraction` of a radius-0.5 sphere's area.
at::Tensor styled(const Mesh& sphere, int percent) {
  if (percent == 0) return test::positions_of(sphere);
  return test::bumpy_positions(sphere, 0.01f, 0.5f - percent / 100.f);
}

void BM_RemeshPass(benchmark::State& state) {
  const Mesh sphere = make_icosphere(static_cast<int>(state.range(0)));
  const at::Tensor stylized = styled(sphere, static_cast<int>(state.range(1)));
  RemeshReport report;
  for (auto _ : state) {
    state.PauseTiming();
    Mesh mesh = sphere;
    state.ResumeTiming();
    report = remesh(mesh, stylized);
    benchmark::DoNotOptimize(report.vertices_after);
  }
  const double changed = static_cast<double>(report.splits.size() + report.collapses.size() + report.flips.size());
  state.counters["V"] = static_cast<double>(report.vertices_before);
  state.counters["splits"] = static_cast<double>(report.splits.size());
  state.counters["collapses"] = static_cast<double>(report.collapses.size());
  state.counters["flips"] = static_cast<double>(report.flips.size());
  state.counters["changed_pct"] = 100.0 * changed / static_cast<double>(report.vertices_before);
}
BENCHMARK(BM_RemeshPass)
    ->ArgsProduct({{5, 6, 7}, {0, 5, 15, 30}})
    ->ArgNames({"level", "cap_pct"})
    ->Unit(benchmark::kMillisecond);

// The same pass's splits by bisection (red_green 0) or red-green (1), at
// the old 25 % growth (both split about as many edges) and at the default
// one pass to the budget (growth 4); 15 % styled cap.
void BM_SplitPattern(benchmark::State& state) {
  const Mesh sphere = make_icosphere(static_cast<int>(state.range(0)));
  const at::Tensor stylized = styled(sphere, 15);
  RemeshOptions options;
  options.red_green = state.range(1) != 0;
  options.growth_per_pass = state.range(2) / 100.f;
  RemeshReport report;
  for (auto _ : state) {
    state.PauseTiming();
    Mesh mesh = sphere;
    state.ResumeTiming();
    report = remesh(mesh, stylized, options);
    benchmark::DoNotOptimize(report.vertices_after);
  }
  state.counters["splits"] = static_cast<double>(report.splits.size());
}
BENCHMARK(BM_SplitPattern)
    ->ArgsProduct({{5, 6}, {0, 1}, {25, 400}})
    ->ArgNames({"level", "red_green", "growth_pct"})
    ->Unit(benchmark::kMillisecond);

// The sizing field alone, absolute (relative 0) or input-relative (1: the
// base mesh's curvature and the spacing lookup on top).
void BM_Sizing(benchmark::State& state) {
  const Mesh sphere = make_icosphere(static_cast<int>(state.range(0)));
  const at::Tensor stylized = styled(sphere, 15);
  const InputSpacing spacing = input_spacing(sphere);
  SizingOptions options;
  options.input_relative = state.range(1) != 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(compute_sizing(sphere, stylized, sphere.n_vertices(), options, &spacing).c);
  }
}
BENCHMARK(BM_Sizing)->ArgsProduct({{5, 6, 7}, {0, 1}})->ArgNames({"level", "relative"})->Unit(benchmark::kMillisecond);

void BM_ToTensors(benchmark::State& state) {
  const Mesh sphere = make_icosphere(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(to_tensors(sphere).vertices.data_ptr());
  state.counters["V"] = static_cast<double>(sphere.n_vertices());
}
BENCHMARK(BM_ToTensors)->DenseRange(5, 7)->ArgName("level")->Unit(benchmark::kMillisecond);

void BM_FromTensors(benchmark::State& state) {
  const MeshTensors t = to_tensors(make_icosphere(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(from_tensors(t.vertices, t.faces, t.ids).n_vertices());
  state.counters["V"] = static_cast<double>(t.vertices.size(0));
}
BENCHMARK(BM_FromTensors)->DenseRange(5, 7)->ArgName("level")->Unit(benchmark::kMillisecond);

void BM_SetPositions(benchmark::State& state) {
  Mesh sphere = make_icosphere(static_cast<int>(state.range(0)));
  const at::Tensor p = test::positions_of(sphere);
  for (auto _ : state) set_positions(sphere, p);
  state.counters["V"] = static_cast<double>(sphere.n_vertices());
}
BENCHMARK(BM_SetPositions)->DenseRange(5, 7)->ArgName("level")->Unit(benchmark::kMillisecond);

// RemeshState::observe, once per iteration of a run: the running moments of
// the loss's gradient (rows in the same order as the last call).
void BM_ObservePush(benchmark::State& state) {
  const Mesh sphere = make_icosphere(static_cast<int>(state.range(0)));
  RemeshState remesh_state(sphere, 60.f);
  const at::Tensor ids = to_tensors(sphere).ids;
  const at::Tensor gradient = at::randn({ids.size(0), 3});
  remesh_state.observe(ids, gradient, 0.9f);
  for (auto _ : state) remesh_state.observe(ids, gradient, 0.9f);
  state.counters["V"] = static_cast<double>(sphere.n_vertices());
}
BENCHMARK(BM_ObservePush)->Arg(6)->Arg(7)->ArgName("level")->Unit(benchmark::kMillisecond);

// read_surface, once per pass: activity and persistence from the push.
void BM_ReadSurface(benchmark::State& state) {
  const Mesh sphere = make_icosphere(static_cast<int>(state.range(0)));
  RemeshState remesh_state(sphere, 60.f);
  remesh_state.observe(to_tensors(sphere).ids, at::randn({static_cast<int64_t>(sphere.n_vertices()), 3}), 0.9f);
  const at::Tensor positions = test::positions_of(sphere);
  for (auto _ : state) benchmark::DoNotOptimize(read_surface(sphere, positions, remesh_state.push, 2));
  state.counters["V"] = static_cast<double>(sphere.n_vertices());
}
BENCHMARK(BM_ReadSurface)->Arg(6)->Arg(7)->ArgName("level")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace r3m
