// textr3mesh: the viewer. `textr3mesh [MESH] [--prompt T]` opens a window;
// --screenshot renders offscreen (OSMesa) and exits; --window-screenshot
// saves the real window after N frames and exits.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "launch.h"
#include "version.h"
#include "r3m/core/errors.h"
#include "r3m/core/runtime.h"
#include "r3m/mesh/io.h"

namespace {

using namespace r3m::viewer;

void add_options(CLI::App& app, LaunchOptions& o, std::string& settings_dir) {
  app.add_option("mesh", o.mesh, "Mesh to open (.obj .ply .off .stl); default meshes/cylinder.obj of the data folder");
  app.add_option("--mesh", o.mesh, "Same as the positional MESH");
  app.add_option("--prompt", o.prompts, "Text prompt (repeatable); default from the data folder's default_config.json");
  app.add_option("--image", o.image, "Image prompt (PNG/JPEG)");
  app.add_option("--target", o.target, "Target mesh guidance (works without CLIP)");
  app.add_option("--model", o.model, "CLIP weights (default: the fetch-model cache)");
  app.add_option("--vocab", o.vocab, "CLIP vocabulary (default: the fetch-model cache)");
  app.add_option("--config", o.config_file, "Stylize config JSON (default: the data folder's default_config.json)");
  app.add_flag("--start", o.start, "Start the run at once");
  app.add_option("--screenshot", o.screenshot, "Render offscreen (no display) to this PNG and exit");
  app.add_option("--window-screenshot", o.window_screenshot, "Save the window to this PNG after --frames and exit");
  app.add_option("--mode", o.mode, "Display for screenshots: colors|grey|heatmap|markers|wireframe|ghost");
  app.add_option("--frames", o.frames, "Frames drawn before a screenshot")->check(CLI::Range(1, 100000));
  app.add_option("--wait-iterations", o.wait_iterations, "With --start: screenshot after this many iterations")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--width", o.width, "Offscreen width in pixels")->check(CLI::Range(320, 8192));
  app.add_option("--height", o.height, "Offscreen height in pixels")->check(CLI::Range(240, 8192));
  app.add_option("--settings-dir", settings_dir, "Where settings.json and imgui.ini live");
  app.set_version_flag("--version", std::string("textr3mesh ") + r3m::app::version());
  app.footer("Data folder: share/textr3mesh beside the installed bin/, or assets/ in a build tree.");
}

}  // namespace

int main(int argc, char** argv) {
  r3m::tune_allocator();
  r3m::silence_openmesh_streams();
  CLI::App app{"TextR3Mesh viewer: stylize a mesh from text and watch it live"};
  LaunchOptions options;
  std::string settings_dir;
  add_options(app, options, settings_dir);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const bool headless = !options.screenshot.empty() || !options.window_screenshot.empty();
  AppOptions app_options;
  app_options.settings_dir = settings_dir.empty() ? default_settings_dir() : std::filesystem::path(settings_dir);
  app_options.persist = !headless;
  try {
    r3m::set_compute_threads(0);
    if (const auto warning = r3m::slow_blas_warning()) std::fprintf(stderr, "warning: %s\n", warning->c_str());
    AppState state(app_options);
    prepare_state(state, options);
    return options.screenshot.empty() ? run_window(state, options) : run_offscreen(state, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "textr3mesh: %s\n", e.what());
    return 2;
  }
}
