// The viewer's GL layer on OSMesa (llvmpipe) at the window size 1280 x 800:
// mesh upload, mesh draw with and without wireframe, one ImGui frame, and a
// clear as the baseline to compare with. Every iteration ends in glFinish:
// llvmpipe renders asynchronously and the work must be inside the timing.
#include <ATen/ATen.h>
#include <benchmark/benchmark.h>
#include <imgui.h>

#include <memory>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "gl/imgui_renderer.h"
#include "gl/mesh_renderer.h"
#include "gl/offscreen_context.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"

namespace {

using namespace r3m::viewer;

constexpr int kWidth = 1280, kHeight = 800;

// One context, renderer and mesh for the whole program (creating a context
// per benchmark would time Mesa's start-up, not the viewer).
struct Scene {
  OffscreenContext context{kWidth, kHeight};
  MeshRenderer renderer{context.gl()};
  MeshGeometry mesh;
  glm::mat4 view_projection{1.0f};
};

MeshGeometry horse_geometry() {  // 43k faces
  r3m::Mesh mesh = r3m::load_mesh(std::string(R3M_SHARED_DATA) + "/meshes/horse.obj").mesh;
  r3m::normalize(mesh);
  const r3m::MeshTensors t = r3m::to_tensors(mesh);
  MeshGeometry g;
  const at::Tensor v = t.vertices.contiguous();
  g.positions.assign(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
  const at::Tensor f = t.faces.to(at::kInt).contiguous();
  g.faces.assign(f.data_ptr<int32_t>(), f.data_ptr<int32_t>() + f.numel());
  for (std::size_t i = 0; i < g.positions.size(); ++i) g.colors.push_back(0.4f + 0.5f * (g.positions[i] + 0.5f));
  return g;
}

Scene& scene() {
  static const std::unique_ptr<Scene> s = [] {
    auto p = std::make_unique<Scene>();
    p->mesh = horse_geometry();
    p->renderer.upload_mesh(p->mesh);
    const glm::mat4 view = glm::lookAt(glm::vec3(0.9f, 0.6f, 2.0f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
    const glm::mat4 proj = glm::perspective(glm::radians(60.0f), float(kWidth) / kHeight, 0.1f, 10.0f);
    p->view_projection = proj * view;
    return p;
  }();
  s->context.make_current();
  return *s;
}

void BM_ClearFinish(benchmark::State& state) {
  const GlApi& gl = scene().context.gl();
  gl.Viewport(0, 0, kWidth, kHeight);
  gl.ClearColor(0.16f, 0.17f, 0.2f, 1.0f);
  for (auto _ : state) {
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.Finish();
  }
}
BENCHMARK(BM_ClearFinish)->Unit(benchmark::kMillisecond);

void BM_UploadMesh(benchmark::State& state) {
  Scene& s = scene();
  for (auto _ : state) {
    s.renderer.upload_mesh(s.mesh);
    s.context.gl().Finish();
  }
  state.counters["faces"] = static_cast<double>(s.renderer.face_count());
}
BENCHMARK(BM_UploadMesh)->Unit(benchmark::kMillisecond);

// The closed-mesh test every upload runs (part of BM_UploadMesh), alone.
void BM_Closedness(benchmark::State& state) {
  const MeshGeometry& mesh = scene().mesh;
  for (auto _ : state) benchmark::DoNotOptimize(closedness(mesh));
}
BENCHMARK(BM_Closedness)->Unit(benchmark::kMillisecond);

void BM_DrawColors(benchmark::State& state) {  // arg: wireframe off / on
  Scene& s = scene();
  s.renderer.upload_mesh(s.mesh);
  DrawOptions o;
  o.wireframe = state.range(0) != 0;
  for (auto _ : state) {
    s.renderer.draw(s.view_projection, {0, 0, kWidth, kHeight}, o);
    s.context.gl().Finish();
  }
  state.counters["faces"] = static_cast<double>(s.renderer.face_count());
}
BENCHMARK(BM_DrawColors)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A panel like the viewer's: text, buttons, a slider, a plot, a combo.
void build_panel(float& value) {
  ImGui::NewFrame();
  ImGui::SetNextWindowPos(ImVec2(10, 10));
  ImGui::SetNextWindowSize(ImVec2(360, 520));
  ImGui::Begin("Stylize");
  ImGui::Text("step 120 / 1500   loss 0.4312");
  for (int i = 0; i < 6; ++i) ImGui::Button(("Action " + std::to_string(i)).c_str());
  ImGui::SliderFloat("learning rate", &value, 0.0f, 1.0f);
  float curve[64];
  for (int i = 0; i < 64; ++i) curve[i] = 1.0f / (1.0f + 0.1f * static_cast<float>(i));
  ImGui::PlotLines("loss", curve, 64, 0, nullptr, 0.0f, 1.0f, ImVec2(0, 80));
  for (int i = 0; i < 20; ++i) ImGui::Text("log line %d: remesh split 12 collapse 7 flip 30", i);
  ImGui::End();
  ImGui::Render();
}

void BM_ImGuiFrame(benchmark::State& state) {
  const GlApi& gl = scene().context.gl();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(kWidth, kHeight);
  io.DeltaTime = 1.0f / 60.0f;
  {
    ImGuiRenderer imgui(gl);
    float value = 0.3f;
    for (auto _ : state) {
      build_panel(value);
      gl.Viewport(0, 0, kWidth, kHeight);
      gl.Clear(GL_COLOR_BUFFER_BIT);
      imgui.render(ImGui::GetDrawData());
      gl.Finish();
    }
    state.counters["vertices"] = static_cast<double>(ImGui::GetDrawData()->TotalVtxCount);
  }
  ImGui::DestroyContext();
}
BENCHMARK(BM_ImGuiFrame)->Unit(benchmark::kMillisecond);

}  // namespace
