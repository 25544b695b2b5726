// --screenshot: the same frames as the window, drawn into an OSMesa context
// with no display and no input.
#include <chrono>
#include <cstdio>
#include <thread>

#include "actions.h"
#include "gl/offscreen_context.h"
#include "launch.h"
#include "viewer.h"

namespace r3m::viewer {

int run_offscreen(AppState& state, const LaunchOptions& options) {
  OffscreenContext context(options.width, options.height);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // a screenshot never changes the user's layout
  io.DisplaySize = ImVec2(static_cast<float>(options.width), static_cast<float>(options.height));
  int status = 0;
  {
    Viewer viewer(context.gl(), state);
    for (;;) {
      io.DeltaTime = 1.0f / 60.0f;
      viewer.frame(options.width, options.height);
      if (screenshot_ready(state, options, viewer.frames())) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(15));  // leave the cores to the optimizer
    }
    write_rgb_png(options.screenshot, context.read_rgb(), options.width, options.height);
    if (!state.banner_error.empty()) status = 2;
    shutdown(state);
  }
  ImGui::DestroyContext();
  if (status != 0) std::fprintf(stderr, "textr3mesh: %s\n", state.banner_error.c_str());
  return status;
}

}  // namespace r3m::viewer
