// Forward + backward of 15 views at 224 x 224 (the stylizer's per-set load)
// on meshes of ~1k, ~50k and ~200k faces, one and two threads; and a
// turntable's 36 frames at 256: rendered, then encoded as a GIF, with PNG
// encoding of the same frames as the baseline of the encoder.
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "r3m/core/runtime.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/mesh/primitives.h"
#include "r3m/render/gif.h"
#include "r3m/render/image_io.h"
#include "r3m/render/renderer.h"
#include "r3m/render/turntable.h"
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

// 36 frames of person.obj at 256 x 256, colored by position (many colors).
const at::Tensor& turntable_of_person() {
  static const at::Tensor frames = [] {
    const r3m::MeshTensors m = bench_mesh(1);
    r3m::TurntableOptions o;
    o.render.size = 256;
    return r3m::turntable_frames(m.vertices, m.faces, (m.vertices + 0.5).clamp(0, 1), o);
  }();
  return frames;
}

void BM_TurntableFrames(benchmark::State& state) {
  r3m::tune_allocator();
  const r3m::MeshTensors m = bench_mesh(1);
  r3m::TurntableOptions o;
  o.render.size = 256;
  for (auto _ : state) benchmark::DoNotOptimize(r3m::turntable_frames(m.vertices, m.faces, at::Tensor(), o).data_ptr());
}

void BM_EncodeGif(benchmark::State& state) {
  const at::Tensor& frames = turntable_of_person();
  for (auto _ : state) benchmark::DoNotOptimize(r3m::encode_gif(frames).size());
}

// Baseline: the same 36 frames as PNGs (stb, through the atomic writer to /dev/shm or /tmp).
void BM_WritePngs(benchmark::State& state) {
  const at::Tensor& frames = turntable_of_person();
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  for (auto _ : state) {
    for (int64_t f = 0; f < frames.size(0); ++f) r3m::write_png(dir / "r3m_bench_frame.png", frames[f]);
  }
  std::filesystem::remove(dir / "r3m_bench_frame.png");
}

void args(benchmark::internal::Benchmark* b) {
  for (int64_t mesh : {0, 1, 2})
    for (int64_t threads : {1, 2}) b->Args({mesh, threads});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK(BM_RenderFwdBwd)->Apply(args);
BENCHMARK(BM_RenderFwdBwdNoAA)->Apply(args);
BENCHMARK(BM_RenderForward)->Apply(args);
BENCHMARK(BM_TurntableFrames)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EncodeGif)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WritePngs)->Unit(benchmark::kMillisecond)->UseRealTime();
