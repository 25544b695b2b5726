// Mesh core hot paths: loading + validation, tensor conversion, export, and
// reading time per MB of every format from 100 KB to 50 MB (linear time).
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <tiny_obj_loader.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// ---------------------------------------------------------------------------
// Read time per MB by format and size: a wavy n x n grid written in each
// format (generated here, never committed); bytes_per_second should not
// fall as the file grows.
//
// glibc hands buffers over 32 MB back to the kernel on free, so without
// this every 50 MB iteration would touch fresh pages while smaller sizes
// reuse the heap; on this sandboxed machine a fresh page costs ~24 us
// (about 6 ms per MB), which would measure the kernel, not the reader.
// Set R3M_BENCH_FRESH_PAGES=1 to measure with the default allocator.
// ---------------------------------------------------------------------------

const bool kHeapKept = [] {
  if (std::getenv("R3M_BENCH_FRESH_PAGES")) return false;
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  return true;
}();

enum Format { kObj, kPlyAscii, kPlyBinary, kOff, kStlAscii, kStlBinary };
const char* const kFormatExt[] = {"obj", "ply", "ply", "off", "stl", "stl"};

struct Grid {
  int n;
  float x(int i) const { return static_cast<float>(i) * 0.0123456789f; }
  float z(int i, int j) const { return std::sin(x(i)) * std::cos(x(j)) * 0.25f; }
  int id(int i, int j) const { return i * n + j; }
  template <typename F>
  void triangles(F&& emit) const {
    for (int i = 0; i + 1 < n; ++i) {
      for (int j = 0; j + 1 < n; ++j) {
        emit(id(i, j), id(i + 1, j), id(i + 1, j + 1));
        emit(id(i, j), id(i + 1, j + 1), id(i, j + 1));
      }
    }
  }
  long n_triangles() const { return 2L * (n - 1) * (n - 1); }
};

void append(std::string& out, const char* fmt, double a, double b, double c) {
  char line[128];
  out.append(line, static_cast<std::size_t>(std::snprintf(line, sizeof line, fmt, a, b, c)));
}

template <typename T>
void append_raw(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

std::string grid_text(Format f, const Grid& g) {
  std::string out;
  const int nv = g.n * g.n;
  auto corner = [&g](int v, int a) { return a == 0 ? g.x(v / g.n) : a == 1 ? g.x(v % g.n) : g.z(v / g.n, v % g.n); };
  auto vertices = [&](const char* fmt) {
    for (int v = 0; v < nv; ++v) append(out, fmt, corner(v, 0), corner(v, 1), corner(v, 2));
  };
  switch (f) {
    case kObj:
      vertices("v %.7g %.7g %.7g\n");
      g.triangles([&](int a, int b, int c) { append(out, "f %.0f %.0f %.0f\n", a + 1, b + 1, c + 1); });
      break;
    case kPlyAscii:
    case kOff:
      out = f == kOff ? "OFF\n" + std::to_string(nv) + " " + std::to_string(g.n_triangles()) + " 0\n"
                      : "ply\nformat ascii 1.0\nelement vertex " + std::to_string(nv) +
                            "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                            std::to_string(g.n_triangles()) + "\nproperty list uchar int vertex_indices\nend_header\n";
      vertices("%.7g %.7g %.7g\n");
      g.triangles([&](int a, int b, int c) { append(out, "3 %.0f %.0f %.0f\n", a, b, c); });
      break;
    case kPlyBinary:
      out = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(nv) +
            "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(g.n_triangles()) +
            "\nproperty list uchar int vertex_indices\nend_header\n";
      for (int v = 0; v < nv; ++v) {
        for (int a = 0; a < 3; ++a) append_raw(out, corner(v, a));
      }
      g.triangles([&](int a, int b, int c) {
        append_raw(out, std::uint8_t{3});
        for (int k : {a, b, c}) append_raw(out, std::int32_t{k});
      });
      break;
    case kStlAscii:
      out = "solid grid\n";
      g.triangles([&](int a, int b, int c) {
        out += "facet normal 0 0 1\n outer loop\n";
        for (int k : {a, b, c}) append(out, "  vertex %.7g %.7g %.7g\n", corner(k, 0), corner(k, 1), corner(k, 2));
        out += " endloop\nendfacet\n";
      });
      out += "endsolid grid\n";
      break;
    case kStlBinary:
      out.assign(80, ' ');
      append_raw(out, static_cast<std::uint32_t>(g.n_triangles()));
      g.triangles([&](int a, int b, int c) {
        for (int k = 0; k < 3; ++k) append_raw(out, 0.f);
        for (int v : {a, b, c}) {
          for (int k = 0; k < 3; ++k) append_raw(out, corner(v, k));
        }
        append_raw(out, std::uint16_t{0});
      });
      break;
  }
  return out;
}

// A grid whose file in format `f` is about `bytes` long.
std::string grid_file_of_size(Format f, double bytes) {
  const double per_vertex = static_cast<double>(grid_text(f, Grid{60}).size()) / (60.0 * 60.0);
  return grid_text(f, Grid{static_cast<int>(std::sqrt(bytes / per_vertex)) + 2});
}

// Times `read` on a generated file of the benchmark's format and size.
template <typename Read>
void time_read(benchmark::State& state, Read&& read) {
  const auto format = static_cast<Format>(state.range(0));
  const std::string text = grid_file_of_size(format, static_cast<double>(state.range(1)) * 1024.0);
  const auto path =
      std::filesystem::temp_directory_path() / ("r3m-bench-" + std::to_string(::getpid()) + "." + kFormatExt[format]);
  std::ofstream(path, std::ios::binary) << text;
  benchmark::DoNotOptimize(read(path));  // warms the heap: a single timed iteration must not pay first-touch pages
  for (auto _ : state) benchmark::DoNotOptimize(read(path));
  std::filesystem::remove(path);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
  state.counters["MB"] = static_cast<double>(text.size()) / 1e6;
  state.counters["heap_kept"] = kHeapKept;
}

void BM_ReadFormat(benchmark::State& state) {
  time_read(state, [](const std::filesystem::path& path) { return r3m::read_mesh_soup(path).indices.size(); });
}

// Baseline in the same run: tinyobjloader (the OBJ reader before the strict one).
void BM_TinyObjLoader(benchmark::State& state) {
  time_read(state, [](const std::filesystem::path& path) {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warnings, errors;
    tinyobj::LoadObj(&attrib, &shapes, &materials, &warnings, &errors, path.c_str(), nullptr, false);
    return shapes.empty() ? 0 : shapes[0].mesh.indices.size();
  });
}
BENCHMARK(BM_TinyObjLoader)
    ->ArgsProduct({{kObj}, {100, 1024, 10 * 1024, 50 * 1024}})
    ->ArgNames({"format", "KB"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadFormat)
    ->ArgsProduct({{kObj, kPlyAscii, kPlyBinary, kOff, kStlAscii, kStlBinary}, {100, 1024, 10 * 1024, 50 * 1024}})
    ->ArgNames({"format", "KB"})
    ->Unit(benchmark::kMillisecond);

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
