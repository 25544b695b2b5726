#pragma once
/// How textr3mesh was started, and the two frame loops: the GLFW window and
/// OSMesa offscreen (--screenshot, no display needed).
#include <cstdint>
#include <string>

#include "app_state.h"

namespace r3m::viewer {

struct LaunchOptions {
  std::string mesh;                  ///< "" = the default mesh from assets/
  std::vector<std::string> prompts;  ///< "" = the default prompt from assets/
  std::string image, target, model, vocab, config_file;
  bool start = false;                ///< start the run at once
  std::string screenshot;            ///< offscreen PNG (OSMesa), then exit
  std::string window_screenshot;     ///< PNG of the real window after `frames`, then exit
  std::string mode;                  ///< colors|grey|heatmap|markers|wireframe|ghost ("" = the defaults)
  int frames = 3;                    ///< frames drawn before a screenshot
  std::int64_t wait_iterations = 0;  ///< with --start: also wait for this many iterations
  int width = 1280, height = 800;
};

/// Fills a fresh AppState: settings, config, prompt, mesh, display mode.
/// Throws r3m::Error with one line for bad arguments or an unreadable mesh.
void prepare_state(AppState& state, const LaunchOptions& options);

/// Exit codes: 0 done, 2 bad input or no GL context.
int run_window(AppState& state, const LaunchOptions& options);
int run_offscreen(AppState& state, const LaunchOptions& options);

/// Whether a screenshot may be taken: frames drawn and, when waiting for
/// iterations, the run got there (or ended).
bool screenshot_ready(const AppState& state, const LaunchOptions& options, std::int64_t frames_drawn);

}  // namespace r3m::viewer
