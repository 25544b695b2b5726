// Forward + backward of 15 views at 224 x 224 (the stylizer's per-set load)
// on meshes of ~1k, ~50k and ~200k faces, one and two threads.
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>

#include <map>

#include "r3m/core/runtime.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/mesh/primitives.h"
#include "r3m/render/renderer.h"
#include "r3m/render/views.h"

namespace {

// 0: icosphere level 3 (1,280 faces); 1: person.obj (48,918); 2: cylinder (~200k).
r3m::MeshTensors bench_mesh(int64_t which) {
  static std::map<int64_t, r3m::MeshTensors> cache;
  if (auto it = cache.find(which); it != cache.end()) return it->second;
  r3m::Mesh mesh;
  if (which == 0) mesh = r3m::make_icosphere(3);
  if (which == 1) mesh = r3m::load_mesh(std::string(R3M_SHARED_DATA) + "/meshes/person.obj").mesh;
  if (which == 2) mesh = r3m::make_cylinder(400, 250, 0.3f, 1.0f);
  r3m::normalize(mesh);
  return cache[which] = r3m::to_tensors(mesh);
}

void run(benchmark::State& state, bool antialias, bool backward) {
  r3m::tune_allocator();  // as every executable does first; otherwise page faults dominate (docs/render.md)
  const r3m::MeshTensors m = bench_mesh(state.range(0));
  at::set_num_threads(static_cast<int>(state.range(1)));
  r3m::FrontViewOptions fo;
  fo.n_views = 15;
  const r3m::ViewSet vs = r3m::sample_front_views(fo, 0);
  const r3m::Cameras cams = r3m::orbit_cameras(vs.radius, vs.elev, vs.azim);
  r3m::RenderOptions o;
  o.antialias = antialias;
  const r3m::EdgeTopology topo = r3m::build_edge_topology(m.faces, m.vertices.size(0));
  const at::Tensor colors = at::full({m.vertices.size(0), 3}, 0.6f);
  for (auto _ : state) {
    const at::Tensor v = m.vertices.clone().set_requires_grad(backward);
    const at::Tensor c = colors.clone().set_requires_grad(backward);
    const at::Tensor img = r3m::render(v, m.faces, c, cams, o, topo).image;
    if (backward) img.mean().backward();
    benchmark::DoNotOptimize(img.data_ptr<float>());
  }
  state.counters["faces"] = static_cast<double>(m.faces.size(0));
}

void BM_RenderFwdBwd(benchmark::State& s) { run(s, true, true); }
void BM_RenderFwdBwdNoAA(benchmark::State& s) { run(s, false, true); }
void BM_RenderForward(benchmark::State& s) { run(s, true, false); }

void args(benchmark::internal::Benchmark* b) {
  for (int64_t mesh : {0, 1, 2})
    for (int64_t threads : {1, 2}) b->Args({mesh, threads});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK(BM_RenderFwdBwd)->Apply(args);
BENCHMARK(BM_RenderFwdBwdNoAA)->Apply(args);
BENCHMARK(BM_RenderForward)->Apply(args);
