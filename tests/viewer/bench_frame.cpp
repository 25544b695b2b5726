// The viewer's frame loop at 1280 x 800 on OSMesa with the horse (21.9k
// vertices, 43.7k faces): a frame whose snapshot is unchanged (the baseline:
// panels + draw) against one that must take a new snapshot to the GPU
// (tensors -> arrays, heatmap values and range, marker anchors, upload), and
// the CPU parts of that path alone.
#include <benchmark/benchmark.h>

#include "actions.h"
#include "gl/offscreen_context.h"
#include "viewer.h"

namespace r3m::viewer {
namespace {

constexpr int kWidth = 1280, kHeight = 800;

struct Fixture {
  OffscreenContext context{kWidth, kHeight};
  AppState state{AppOptions{"/nonexistent", false}};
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

void run_frames(benchmark::State& bench, bool new_snapshot, Surface surface, bool markers = true) {
  Fixture f;
  f.state.display.surface = surface;
  f.state.display.markers = markers;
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

BENCHMARK(BM_FrameUnchangedSnapshot)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrameNewSnapshot)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrameNewSnapshotHeatmap)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MarkerAnchors)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HeatValuesAndRange)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace r3m::viewer
