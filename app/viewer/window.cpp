// The GLFW window: GL 3.3 core through glfwGetProcAddress (GLFW loads libGL
// itself; the binary links only OSMesa), ImGui's GLFW input backend, our
// own ImGui renderer.
#define GLFW_INCLUDE_NONE  // GL types come from glcorearb.h (gl_api.h), not GLFW's gl.h
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>
#include <vector>

#include "actions.h"
#include "launch.h"
#include "viewer.h"

namespace r3m::viewer {

namespace {

GlProc glfw_proc(const char* name) { return reinterpret_cast<GlProc>(glfwGetProcAddress(name)); }

// The window's user pointer: where input callbacks leave their news.
struct WindowInput {
  AppState* state = nullptr;
  bool arrived = false;      ///< any input since the last frame
  std::vector<int> pressed;  ///< keys pressed since the last frame
  std::vector<int> tapped;   ///< of those, released again before it
};

WindowInput& input_of(GLFWwindow* window) { return *static_cast<WindowInput*>(glfwGetWindowUserPointer(window)); }

void on_drop(GLFWwindow* window, int count, const char** paths) {
  input_of(window).arrived = true;
  if (count > 0) input_of(window).state->pending_open = paths[0];  // opened by the next frame, on the UI thread
}

// Every event that can change what the window shows marks input; installed
// before ImGui's backend, which chains its own callbacks to these.
void track_input(GLFWwindow* window) {
  glfwSetCursorPosCallback(window, [](GLFWwindow* w, double, double) { input_of(w).arrived = true; });
  glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int, int, int) { input_of(w).arrived = true; });
  glfwSetScrollCallback(window, [](GLFWwindow* w, double, double) { input_of(w).arrived = true; });
  glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int) {
    WindowInput& in = input_of(w);
    in.arrived = true;
    if (key < 0 || key >= static_cast<int>(IM_ARRAYSIZE(ImGuiIO::KeysDown))) return;
    if (action == GLFW_PRESS) in.pressed.push_back(key);
    if (action == GLFW_RELEASE && std::count(in.pressed.begin(), in.pressed.end(), key)) in.tapped.push_back(key);
  });
  glfwSetCharCallback(window, [](GLFWwindow* w, unsigned int) { input_of(w).arrived = true; });
  glfwSetCursorEnterCallback(window, [](GLFWwindow* w, int) { input_of(w).arrived = true; });
  glfwSetWindowFocusCallback(window, [](GLFWwindow* w, int) { input_of(w).arrived = true; });
  glfwSetFramebufferSizeCallback(window, [](GLFWwindow* w, int, int) { input_of(w).arrived = true; });
  glfwSetWindowRefreshCallback(window, [](GLFWwindow* w) { input_of(w).arrived = true; });
  glfwSetDropCallback(window, on_drop);
}

// GLFW's lifetime and the window as one object, so every exit path cleans up.
struct GlfwWindow {
  GLFWwindow* window = nullptr;
  GlfwWindow(const AppSettings& s) {
    if (!glfwInit()) throw GlError("cannot initialise GLFW: no display? (use --screenshot for offscreen renders)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window = glfwCreateWindow(s.window_width, s.window_height, "TextR3Mesh", nullptr, nullptr);
    if (!window) {
      glfwTerminate();
      throw GlError("cannot open an OpenGL 3.3 window; check the display and its GL driver");
    }
    if (s.window_x >= 0 && s.window_y >= 0) glfwSetWindowPos(window, s.window_x, s.window_y);
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);  // vsync: 60 fps without spinning a core the optimizer wants
  }
  ~GlfwWindow() {
    glfwDestroyWindow(window);
    glfwTerminate();
  }
};

void remember_placement(GLFWwindow* window, AppSettings& s) {
  glfwGetWindowPos(window, &s.window_x, &s.window_y);
  glfwGetWindowSize(window, &s.window_width, &s.window_height);
}

// Ctrl+C in the terminal closes the window the normal way (the run's outputs
// are written); the handler may only set a lock-free flag.
std::atomic<bool>& interrupted() {
  static std::atomic<bool> flag{false};
  return flag;
}

struct FramebufferSize {
  int width = 0, height = 0;
};

// One frame: the window's input into ImGui, then the viewer's frame. A key
// pressed and released since the last frame is shown down for this one:
// ImGui 1.86 reads key state per frame and would miss the tap.
FramebufferSize draw_frame(GLFWwindow* window, Viewer& viewer) {
  WindowInput& input = input_of(window);
  input.arrived = false;
  ImGui_ImplGlfw_NewFrame();
  ImGuiIO& io = ImGui::GetIO();
  for (int key : input.tapped) io.KeysDown[key] = true;
  FramebufferSize size;
  glfwGetFramebufferSize(window, &size.width, &size.height);
  viewer.frame(size.width, size.height);
  for (int key : input.tapped) io.KeysDown[key] = false;
  input.pressed.clear();
  input.tapped.clear();
  return size;
}

// Shows the frame, at most 60 a second even where vsync is off (Xvfb, some
// drivers): a spinning UI thread would take a core from the optimizer.
void present(GLFWwindow* window, std::chrono::steady_clock::time_point& frame_start) {
  glfwSwapBuffers(window);
  constexpr auto kFrame = std::chrono::microseconds(16667);
  const auto elapsed = std::chrono::steady_clock::now() - frame_start;
  if (elapsed < kFrame) std::this_thread::sleep_for(kFrame - elapsed);
  frame_start = std::chrono::steady_clock::now();
}

// On close, the window keeps drawing (and says why) until the worker has
// finished its iteration, instead of freezing for it.
void finish_iteration(GLFWwindow* window, Viewer& viewer, AppState& state) {
  const RunPhase phase = state.run.phase();
  if (phase != RunPhase::Running && phase != RunPhase::Paused) return;
  state.closing = true;
  state.run.stop();
  auto frame_start = std::chrono::steady_clock::now();
  while (state.run.phase() == RunPhase::Running || state.run.phase() == RunPhase::Paused) {
    glfwPollEvents();
    draw_frame(window, viewer);
    present(window, frame_start);
  }
}

}  // namespace

int run_window(AppState& state, const LaunchOptions& options) {
  GlfwWindow glfw(state.settings);
  const GlApi gl = GlApi::load(glfw_proc);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  const std::string ini = (state.options.settings_dir / "imgui.ini").string();
  ImGui::GetIO().IniFilename = state.options.persist ? ini.c_str() : nullptr;
  if (state.options.persist) std::filesystem::create_directories(state.options.settings_dir);
  WindowInput input;
  input.state = &state;
  glfwSetWindowUserPointer(glfw.window, &input);
  track_input(glfw.window);
  ImGui_ImplGlfw_InitForOther(glfw.window, true);
  int status = 0;
  {
    Viewer viewer(gl, state);
    const bool shooting = !options.window_screenshot.empty();
    auto frame_start = std::chrono::steady_clock::now();
    std::signal(SIGINT, [](int) { interrupted() = true; });
    std::signal(SIGTERM, [](int) { interrupted() = true; });
    while (!glfwWindowShouldClose(glfw.window) && !state.quit_requested && !interrupted()) {
      // Idle: wake 20 times a second to look at the run, draw only when
      // something changed (a screenshot run draws every frame).
      glfwWaitEventsTimeout(viewer.needs_frame(false) ? 0.0 : 0.05);
      if (!shooting && !viewer.needs_frame(input.arrived)) continue;
      const FramebufferSize size = draw_frame(glfw.window, viewer);
      if (shooting && screenshot_ready(state, options, viewer.frames())) {
        write_rgb_png(options.window_screenshot, read_pixels_rgb(gl, size.width, size.height), size.width, size.height);
        if (!state.banner_error.empty()) status = 2;
        break;
      }
      present(glfw.window, frame_start);
    }
    remember_placement(glfw.window, state.settings);
    finish_iteration(glfw.window, viewer, state);
    shutdown(state);  // writes the run's outputs: nothing is lost on close
  }
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  if (status != 0) std::fprintf(stderr, "textr3mesh: %s\n", state.banner_error.c_str());
  return status;
}

}  // namespace r3m::viewer
