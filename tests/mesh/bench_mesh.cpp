// Mesh core hot paths: loading + validation, tensor conversion, export.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"

namespace {

const std::string kCandle = std::string(R3M_SHARED_DATA) + "/meshes/candle.obj";

// Baseline for the load benchmark: tinyobjloader-free raw read of the same bytes.
void BM_ReadFileBytes(benchmark::State& state) {
  for (auto _ : state) {
    std::ifstream in(kCandle, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    benchmark::DoNotOptimize(ss.str().size());
  }
}
BENCHMARK(BM_ReadFileBytes)->Unit(benchmark::kMillisecond);

void BM_LoadCandleObj(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(r3m::load_mesh(kCandle).mesh.n_faces());
}
BENCHMARK(BM_LoadCandleObj)->Unit(benchmark::kMillisecond);

void BM_ToTensors(benchmark::State& state) {
  const r3m::Mesh mesh = r3m::make_icosphere(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(r3m::to_tensors(mesh).vertices.data_ptr());
  state.counters["vertices"] = static_cast<double>(mesh.n_vertices());
}
BENCHMARK(BM_ToTensors)->Arg(5)->Arg(7)->Unit(benchmark::kMillisecond);

void BM_FromTensors(benchmark::State& state) {
  const r3m::MeshTensors t = r3m::to_tensors(r3m::make_icosphere(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(r3m::from_tensors(t.vertices, t.faces, t.ids).n_faces());
}
BENCHMARK(BM_FromTensors)->Arg(5)->Arg(7)->Unit(benchmark::kMillisecond);

void BM_WritePly(benchmark::State& state) {
  const r3m::Mesh mesh = r3m::make_icosphere(7);
  for (auto _ : state) {
    std::ostringstream out;
    r3m::write_ply(mesh, out);
    benchmark::DoNotOptimize(out.str().size());
  }
}
BENCHMARK(BM_WritePly)->Unit(benchmark::kMillisecond);

void BM_WriteObj(benchmark::State& state) {
  const r3m::Mesh mesh = r3m::make_icosphere(7);
  for (auto _ : state) {
    std::ostringstream out;
    r3m::write_obj(mesh, out);
    benchmark::DoNotOptimize(out.str().size());
  }
}
BENCHMARK(BM_WriteObj)->Unit(benchmark::kMillisecond);

}  // namespace
