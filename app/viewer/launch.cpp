#include "launch.h"

#include <initializer_list>

#include "actions.h"
#include "data_dir.h"
#include "r3m/core/errors.h"

namespace r3m::viewer {

namespace fs = std::filesystem;

namespace {

// The first of the given values that is set (command line, config, settings).
std::string first_set(std::initializer_list<std::string> paths) {
  for (const std::string& p : paths) {
    if (!p.empty()) return p;
  }
  return "";
}

const char* const kModes[] = {"colors", "grey", "heatmap", "markers", "wireframe", "ghost"};

void check_mode(const std::string& mode) {
  if (mode.empty()) return;
  for (const char* known : kModes) {
    if (mode == known) return;
  }
  throw ConfigError("--mode '" + mode + "' is unknown; use colors, grey, heatmap, markers, wireframe or ghost");
}

// Each mode is one display: markers only show in their own.
void apply_mode(AppState& state, const std::string& mode) {
  DisplaySettings& d = state.display;
  if (mode.empty()) return;
  d.markers = mode == "markers";
  if (mode == "colors") {
    d.surface = Surface::Colors;
  } else if (mode == "grey") {
    d.surface = Surface::Grey;
  } else if (mode == "heatmap") {
    d.surface = Surface::Heatmap;
  } else if (mode == "wireframe") {
    d.wireframe = true;
  } else if (mode == "ghost") {
    d.ghost = true;
    d.base_mesh = true;
  } else if (mode == "markers") {
    d.surface = Surface::Grey;  // markers read best on grey
    if (!state.run.has_session()) preview_remesh(state);
  }
}

}  // namespace

void prepare_state(AppState& state, const LaunchOptions& o) {
  check_mode(o.mode);
  std::string warning;
  state.settings = load_settings(state.options.settings_dir / "settings.json", &warning);
  if (!warning.empty()) state.log.warning(warning);
  // The data folder only when a default is used: --config and a mesh need none.
  const std::string config_file =
      o.config_file.empty() ? (app::data_dir() / "default_config.json").string() : o.config_file;
  state.config = config_from_file(config_file);
  std::vector<std::string> lines = o.prompts;  // the command line's prompts, else the config's
  if (lines.empty()) {
    for (const auto& p : state.config.prompts) lines.push_back(p.text);
  }
  std::string prompt;
  for (const std::string& line : lines) prompt += (prompt.empty() ? "" : "\n") + line;
  state.prompt.text = prompt;
  if (!state.settings.prompt.empty() && state.settings.prompt != prompt) {
    state.prompt.history.push_back(state.settings.prompt);
  }
  state.prompt.image = first_set({o.image, state.config.image_prompt});
  // The last session's target too (a relaunch keeps it), while its file is there.
  const std::string& remembered = state.settings.target_mesh;
  state.prompt.target = first_set(
      {o.target, state.config.target_mesh, !remembered.empty() && fs::is_regular_file(remembered) ? remembered : ""});
  state.settings.target_mesh = state.prompt.target;
  state.settings.model = first_set({o.model, state.config.model, state.settings.model});
  state.settings.vocab = first_set({o.vocab, state.config.vocab, state.settings.vocab});
  const std::string mesh = o.mesh.empty() ? (app::data_dir() / "meshes" / "cylinder.obj").string() : o.mesh;
  if (!open_mesh(state, mesh)) throw InputError(state.banner_error);
  if (o.start) start_run(state);
  apply_mode(state, o.mode);
}

bool screenshot_ready(const AppState& state, const LaunchOptions& options, std::int64_t frames_drawn) {
  if (frames_drawn < options.frames) return false;
  if (!options.start || options.wait_iterations <= 0) return true;
  const RunPhase phase = state.run.phase();
  if (phase == RunPhase::Starting) return false;
  const auto snap = state.run.snapshot();
  const bool ended = phase == RunPhase::Idle || phase == RunPhase::Stopped || phase == RunPhase::Finished;
  return ended || (snap && snap->iteration >= options.wait_iterations);
}

}  // namespace r3m::viewer
