// The viewer's frame loop at 1280 x 800 on OSMesa with the horse (21.9k
// vertices, 43.7k faces): a frame whose snapshot is unchanged (the baseline:
// panels + draw) against one that must take a new snapshot to the GPU
// (tensors -> arrays, heatmap values and range, marker anchors, upload), and
// the CPU parts of that path alone.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "actions.h"
#include "gl/offscreen_context.h"
#include "r3m/eval/coarsen.h"
#include "r3m/mesh/io.h"
#include "viewer.h"

namespace r3m::viewer {
namespace {

constexpr int kWidth = 1280, kHeight = 800;

struct Fixture {
  OffscreenContext context{kWidth, kHeight};
  AppState state{AppOptions{"/nonexistent", false, false}};
  Fixture() {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(kWidth, kHeight);
    io.DeltaTime = 1.0f / 60.0f;
    if (!open_mesh(state, std::string(R3M_SHARED_DATA) + "/meshes/horse.obj")) throw Error(state.banner_error);
    preview_remesh(state);  // markers on screen, as during a run
  }
  ~Fixture() { ImGui::DestroyContext(); }
};

void run_frames(benchmark::State& bench, bool new_snapshot, Surface surface, bool markers = true, bool split = false) {
  Fixture f;
  f.state.display.surface = surface;
  f.state.display.markers = markers;
  f.state.display.split = split;
  Viewer viewer(f.context.gl(), f.state);
  viewer.frame(kWidth, kHeight);
  for (auto _ : bench) {
    // A copy is a new snapshot to the viewer (same tensors, new identity).
    if (new_snapshot) f.state.document->preview = std::make_shared<Snapshot>(*f.state.document->preview);
    viewer.frame(kWidth, kHeight);
    f.context.gl().Finish();  // llvmpipe draws asynchronously: count its work
  }
}

void BM_FrameUnchangedSnapshot(benchmark::State& s) { run_frames(s, false, Surface::Colors); }
void BM_FrameNewSnapshot(benchmark::State& s) { run_frames(s, true, Surface::Colors); }
void BM_FrameUnchangedNoMarkers(benchmark::State& s) { run_frames(s, false, Surface::Colors, false); }
void BM_FrameNewNoMarkers(benchmark::State& s) { run_frames(s, true, Surface::Colors, false); }
// Input | output side by side: the input drawn a second time.
void BM_FrameUnchangedSplitView(benchmark::State& s) { run_frames(s, false, Surface::Colors, true, true); }
BENCHMARK(BM_FrameUnchangedSplitView)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrameUnchangedNoMarkers)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrameNewNoMarkers)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_FrameNewSnapshotHeatmap(benchmark::State& s) { run_frames(s, true, Surface::Heatmap); }

void BM_MarkerAnchors(benchmark::State& bench) {
  Fixture f;
  for (auto _ : bench) benchmark::DoNotOptimize(marker_anchors(*f.state.document->preview));
}

void BM_HeatValuesAndRange(benchmark::State& bench) {
  Fixture f;
  for (auto _ : bench)
    benchmark::DoNotOptimize(robust_range(heat_values(*f.state.document->preview, HeatQuantity::Ratio)));
}

// A pass that split at every vertex (one marker each). Arg 0, the mesh: the
// horse (43.7k faces), suzanne subdivided 1:4 three times (62k), the horse
// subdivided 1:4 (175k), suzanne four times (248k); arg 1: markers all drawn
// (0), thinned to the default cap (1, 4000) or off (2); arg 2: the camera
// turns every frame (an orbiting drag: nothing drawn before can be reused) or
// stays; arg 3: the hidden side of a closed mesh culled (1) or drawn (0: the
// frame before culling; horse is closed, suzanne open). Issue 16 asks >= 30
// fps at 50k and 200k faces with markers on.
std::string bench_mesh(int which) {
  const std::string meshes = std::string(R3M_SHARED_DATA) + "/meshes/";
  if (which == 0) return meshes + "horse.obj";
  Mesh mesh = load_mesh(meshes + (which == 2 ? "horse.obj" : "suzanne.obj")).mesh;
  const int times = which == 1 ? 3 : which == 2 ? 1 : 4;
  for (int i = 0; i < times; ++i) mesh = subdivide_midpoint(mesh);
  const auto path = std::filesystem::temp_directory_path() / ("r3m-bench-mesh-" + std::to_string(which) + ".ply");
  save_mesh(mesh, path.string());
  return path.string();
}

void BM_FrameEveryVertexMarked(benchmark::State& bench) {
  const bool thinned = bench.range(1) != 0, orbit = bench.range(2) != 0;
  OffscreenContext context{kWidth, kHeight};
  AppState state{AppOptions{"/nonexistent", false, false}};
  state.display.markers = bench.range(1) != 2;
  state.display.cull_closed = bench.range(3) != 0;
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(kWidth, kHeight);
  io.DeltaTime = 1.0f / 60.0f;
  if (!open_mesh(state, bench_mesh(static_cast<int>(bench.range(0))))) throw Error(state.banner_error);
  RemeshReport everywhere;
  const at::Tensor v = state.document->preview->vertices.contiguous();
  const float* p = v.data_ptr<float>();
  for (int64_t i = 0; i < v.size(0); ++i)
    everywhere.splits.push_back({static_cast<VertexId>(i), {0, 0}, Vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2])});
  state.markers.add(1, everywhere, 3);
  if (!thinned) state.display.max_markers = 1 << 30;
  {
    Viewer viewer(context.gl(), state);
    viewer.frame(kWidth, kHeight);
    for (auto _ : bench) {
      if (orbit) state.camera.orbit(4.0f, 0.0f);
      viewer.frame(kWidth, kHeight);
      context.gl().Finish();
    }
    bench.counters["faces"] = static_cast<double>(state.document->stats.faces);
    bench.counters["markers"] = static_cast<double>(everywhere.splits.size());
    bench.counters["fps"] = benchmark::Counter(static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
  }
  ImGui::DestroyContext();
}
BENCHMARK(BM_FrameEveryVertexMarked)
    ->Args({0, 0, 0, 1})->Args({0, 1, 0, 1})->Args({2, 0, 0, 1})->Args({2, 1, 0, 1})
    ->Args({1, 1, 0, 1})->Args({3, 1, 0, 1})
    // Orbiting, before / after culling, back to back (the machine is noisy); markers off for their cost.
    ->Args({0, 1, 1, 0})->Args({0, 1, 1, 1})->Args({0, 2, 1, 1})->Args({2, 1, 1, 0})->Args({2, 1, 1, 1})
    ->Args({2, 2, 1, 1})->Args({1, 1, 1, 1})->Args({3, 1, 1, 0})->Args({3, 1, 1, 1})
    ->ArgNames({"mesh", "thinned", "orbit", "cull"})->Unit(benchmark::kMillisecond)->UseRealTime();

// Orbiting the horse subdivided 1:4 (87k vertices, 175k faces, markers
// thinned) while a run of it goes on (arg 1: target-mesh guidance at the
// defaults, the worker on every core) or without one (0, the same run's
// baseline). Issue 35 asks >= 15 fps during a run on llvmpipe; a frame never
// waits on the worker (snapshots are handed over, not locked while drawn).
void BM_OrbitDuringARun(benchmark::State& bench) {
  OffscreenContext context{kWidth, kHeight};
  AppState state{AppOptions{"/nonexistent", false, false}};
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(kWidth, kHeight);
  io.DeltaTime = 1.0f / 60.0f;
  if (!open_mesh(state, bench_mesh(2))) throw Error(state.banner_error);
  state.settings.output_root = (std::filesystem::temp_directory_path() / "r3m-bench-runs").string();
  {
    Viewer viewer(context.gl(), state);
    if (bench.range(0) != 0) {
      state.prompt.text.clear();
      state.prompt.target = std::string(R3M_SOURCE_DIR) + "/assets/meshes/cube.obj";
      start_run(state);
      while (state.run.phase() == RunPhase::Starting) {
        if (const std::string e = state.run.poll(); !e.empty()) throw Error(e);
        viewer.frame(kWidth, kHeight);
      }
      if (state.run.phase() != RunPhase::Running) throw Error("the run did not start: " + state.banner_error);
    }
    viewer.frame(kWidth, kHeight);
    for (auto _ : bench) {
      state.camera.orbit(4.0f, 0.0f);
      viewer.frame(kWidth, kHeight);
      context.gl().Finish();
    }
    bench.counters["vertices"] = static_cast<double>(state.document->stats.vertices);
    bench.counters["iterations"] = state.run.has_session() ? static_cast<double>(state.run.snapshot()->iteration) : 0;
    bench.counters["fps"] = benchmark::Counter(static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
    state.run.reset();  // nothing written: the bench keeps no run folder
  }
  ImGui::DestroyContext();
}
BENCHMARK(BM_OrbitDuringARun)->Arg(0)->Arg(1)->ArgName("run")->Unit(benchmark::kMillisecond)->UseRealTime()
    ->MinTime(10.0);

// A click's pick (issue 16 item 12: a CPU ray cast, no GL readback) through
// the center of the view, on suzanne subdivided 1:4 four times (248k faces).
void BM_PickSubdividedSuzanne(benchmark::State& bench) {
  Mesh mesh = load_mesh(std::string(R3M_SHARED_DATA) + "/meshes/suzanne.obj").mesh;
  for (int i = 0; i < 4; ++i) mesh = subdivide_midpoint(mesh);
  const std::string path = (std::filesystem::temp_directory_path() / "r3m-bench-suzanne-256.ply").string();
  save_mesh(mesh, path);
  AppState state{AppOptions{"/nonexistent", false, false}};
  if (!open_mesh(state, path)) throw Error(state.banner_error);
  const Ray ray = camera_ray(state.camera, 1.0f, glm::vec2(0.0f));
  for (auto _ : bench) benchmark::DoNotOptimize(pick(*state.document->preview, false, ray));
  bench.counters["faces"] = static_cast<double>(state.document->stats.faces);
}
BENCHMARK(BM_PickSubdividedSuzanne)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(BM_FrameUnchangedSnapshot)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrameNewSnapshot)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrameNewSnapshotHeatmap)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MarkerAnchors)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HeatValuesAndRange)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace r3m::viewer
