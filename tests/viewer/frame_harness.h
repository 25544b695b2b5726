#pragma once
// The ImGui side of the frame-loop tests: a context whose io the tests fill
// as the GLFW backend would (mouse, keys, characters), one per test.
#include <imgui.h>

namespace r3m::viewer {

struct ImGuiScope {
  ImGuiScope(int width, int height) {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
    io.DeltaTime = 1.0f / 60.0f;
  }
  ~ImGuiScope() { ImGui::DestroyContext(); }
  /// For panels drawn without a renderer: ImGui needs the font atlas built.
  static void build_fonts() {
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    ImGui::GetIO().Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  }
  ImGuiScope(const ImGuiScope&) = delete;
  ImGuiScope& operator=(const ImGuiScope&) = delete;
};

/// One ImGui frame with `draw` inside a window at the origin of `size` (a
/// panel drawn alone, without a renderer).
template <typename Draw>
void panel_frame(const char* title, ImVec2 size, Draw draw) {
  ImGui::NewFrame();
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(size);
  ImGui::Begin(title);
  draw();
  ImGui::End();
  ImGui::Render();
}

/// A left click at `at` as the backend reports it: down for one frame, then up.
template <typename Frame>
void click(ImVec2 at, Frame frame) {
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = at;
  io.MouseDown[0] = true;
  frame();
  io.MouseDown[0] = false;
  frame();
}

/// A key tapped for one frame (io.KeysDown holds GLFW codes, as the backend writes them).
template <typename Frame>
void tap(int key, Frame frame) {
  ImGuiIO& io = ImGui::GetIO();
  io.KeysDown[key] = true;
  frame();
  io.KeysDown[key] = false;
  frame();
}

}  // namespace r3m::viewer
