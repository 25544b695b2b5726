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
  ImGuiScope(const ImGuiScope&) = delete;
  ImGuiScope& operator=(const ImGuiScope&) = delete;
};

}  // namespace r3m::viewer
