#include "actions.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ATen/ATen.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "r3m/core/memory.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/render/gif.h"
#include "r3m/render/turntable.h"
#include "r3m/stylize/guidance_factory.h"

namespace r3m::viewer {

namespace fs = std::filesystem;
using nlohmann::json;

void report_error(AppState& state, const std::string& message) {
  state.banner_error = message;
  state.log.error(message);
}

void MarkerHistory::add(int64_t iteration, RemeshReport report, std::size_t keep) {
  if (!passes.empty() && passes.back().first == iteration) return;
  passes.emplace_back(iteration, std::move(report));
  while (passes.size() > std::max<std::size_t>(keep, 1)) passes.pop_front();
}

std::shared_ptr<const Snapshot> AppState::current_snapshot() const {
  if (auto snap = run.snapshot()) return snap;
  return document ? document->preview : nullptr;
}

namespace {

// Before an action ends the run: its unwritten iterations go to its folder.
// False (and the banner says why) when that failed: the action must not go on.
bool save_before_ending(AppState& state, const std::string& action) {
  if (!has_unwritten_iterations(state)) return true;
  if (write_run_folder(state)) return true;
  state.banner_error += " (the run was kept: " + action + " would have lost it; fix the Export panel's folder)";
  return false;
}

void forget_run(AppState& state) {
  state.run.reset();
  state.markers.clear();
  state.run_folder.clear();
  state.written_iteration = -1;
}

}  // namespace

bool open_mesh(AppState& state, const std::string& path) {
  try {
    auto doc = open_document(path, LoadOptions{state.settings.lenient_read});
    if (!save_before_ending(state, "opening " + path)) return false;
    forget_run(state);
    state.banner_error.clear();  // the action the banner was about succeeded or was superseded
    state.document = std::move(doc);
    state.mesh_path_input = path;
    state.settings.remember_mesh(path);
    const MeshStats& s = state.document->stats;
    state.log.info("opened " + path + ": " + std::to_string(s.vertices) + " vertices, " + std::to_string(s.faces) +
                   " faces");
    if (!state.document->load_report.empty()) state.log.warning(state.document->load_report);
    frame_mesh(state);
    return true;
  } catch (const RecoverableDefectError& e) {
    report_error(state, std::string(e.what()) + " (tick Lenient read in the Mesh panel to accept it with a warning)");
    return false;
  } catch (const std::exception& e) {
    report_error(state, e.what());
    return false;
  }
}

namespace {

std::vector<WeightedPrompt> prompt_lines(const std::string& text) {
  std::vector<WeightedPrompt> prompts;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    prompts.push_back({line.substr(first, last - first + 1), 1.0});
  }
  return prompts;
}

std::string prompts_json(const std::vector<WeightedPrompt>& prompts) {
  json j = json::array();
  for (const auto& p : prompts) j.push_back({{"text", p.text}, {"weight", p.weight}});
  return j.dump();
}

}  // namespace

StylizeConfig run_config(const AppState& state) {
  StylizeConfig config = state.config;
  config.prompts = prompt_lines(state.prompt.text);
  config.image_prompt = state.prompt.image;
  config.target_mesh = state.prompt.target;
  config.model = state.settings.model;
  config.vocab = state.settings.vocab;
  return config;
}

bool clip_missing(const AppState& state) {
  const StylizeConfig config = run_config(state);
  return !clip_paths(config).exist();
}

UsableGuidance usable_guidance(const AppState& state) {
  UsableGuidance u;
  u.config = run_config(state);
  const bool prompts = !u.config.prompts.empty() || !u.config.image_prompt.empty();
  const bool target = !u.config.target_mesh.empty();
  if (!prompts && !target) {
    u.error = "write a prompt, or choose an image prompt or a target mesh (Prompt panel)";
  } else if (prompts && !clip_paths(u.config).exist()) {
    if (target) {
      u.config.prompts.clear();
      u.config.image_prompt.clear();
      u.prompts_ignored = true;
    } else {
      u.error = "text and image prompts need CLIP weights '" + clip_paths(u.config).weights.string() +
                "': download ViT-B/32 (banner above), choose a weights file (Prompt panel > CLIP model), or set a "
                "target mesh";
    }
  }
  if (needs_clip(u.config)) {  // config.json names the files in use, not "" for the default cache
    const ClipPaths paths = clip_paths(u.config);
    u.config.model = paths.weights.string();
    u.config.vocab = paths.vocab.string();
  }
  return u;
}

namespace {

// The prompt at the front of its history, once (a Start or an Apply again moves it there).
void remember_prompt(PromptState& prompt) {
  if (prompt.text.empty()) return;
  auto& history = prompt.history;
  history.erase(std::remove(history.begin(), history.end(), prompt.text), history.end());
  history.insert(history.begin(), prompt.text);
}

// What settings.json keeps of the Prompt panel (Start and Apply): also undo's "before".
void remember_guidance_inputs(AppState& state) {
  state.settings.prompt = state.prompt.text;
  state.settings.image_prompt = state.prompt.image;
  state.settings.target_mesh = state.prompt.target;
}

}  // namespace

void start_run(AppState& state) {
  if (!state.document) return report_error(state, "open a mesh first (Mesh panel, or drop a file on the window)");
  const UsableGuidance guidance = usable_guidance(state);
  if (!guidance.error.empty()) return report_error(state, guidance.error);
  const StylizeConfig& usable = guidance.config;
  try {
    validate(usable);
  } catch (const std::exception& e) {
    return report_error(state, e.what());
  }
  if (!save_before_ending(state, "restarting")) return;
  forget_run(state);
  state.banner_error.clear();
  state.run.start(state.document->input, usable);
  state.prompt.mark_applied();
  remember_prompt(state.prompt);
  remember_guidance_inputs(state);
}

bool start_needs_confirmation(const RunEstimate& estimate, const MemoryRoom& room) {
  return estimate.total_seconds > kLongRunSeconds || !fits(estimate.memory, room);
}

void request_start(AppState& state) {
  if (!state.run.has_session() && state.estimate && start_needs_confirmation(*state.estimate, memory_room())) {
    state.confirm_start = state.estimate;
    return;
  }
  start_run(state);
}

bool run_extendable(const AppState& state) {
  const auto snap = state.run.snapshot();
  return state.run.phase() == RunPhase::Finished && snap && state.config.iterations > snap->iteration;
}

void toggle_run(AppState& state) {
  const RunPhase phase = state.run.phase();
  if (phase == RunPhase::Running) return state.run.pause();
  if (phase == RunPhase::Paused || phase == RunPhase::Stopped || run_extendable(state)) return state.run.resume();
  if (phase == RunPhase::Idle) request_start(state);
}

void apply_prompt(AppState& state, bool record_undo) {
  if (record_undo) {  // an unchanged field records nothing
    state.undo.record({"prompt", state.settings.prompt, state.prompt.text});
    state.undo.record({"image_prompt", state.settings.image_prompt, state.prompt.image});
    state.undo.record({"target_mesh", state.settings.target_mesh, state.prompt.target});
  }
  remember_guidance_inputs(state);
  remember_prompt(state.prompt);
  if (!state.run.has_session()) return;
  const UsableGuidance guidance = usable_guidance(state);
  if (!guidance.error.empty()) return report_error(state, guidance.error);
  const StylizeConfig& c = guidance.config;
  try {
    // The run's config.json then names the guidance in force, and log.jsonl when it changed.
    state.run.set_field("prompts", prompts_json(c.prompts));
    for (const auto& [field, value] : {std::pair{"image_prompt", c.image_prompt}, {"target_mesh", c.target_mesh},
                                       {"model", c.model}, {"vocab", c.vocab}}) {
      state.run.set_field(field, json(value).dump());
    }
    state.run.apply_guidance(c);
    state.prompt.mark_applied();
  } catch (const std::exception& e) {
    report_error(state, e.what());
  }
}

std::string field_value(const AppState& state, const std::string& field) {
  const std::map<std::string, std::string> values = config_field_values(state.config);
  const auto it = values.find(field);
  return it == values.end() ? "null" : it->second;
}

std::map<std::string, std::string> field_values(const AppState& state) { return config_values(state.config); }

std::map<std::string, std::string> config_values(const StylizeConfig& c) { return config_field_values(c); }

bool edit_field(AppState& state, const std::string& field, const std::string& json_value, bool record_undo) {
  const std::string before = field_value(state, field);
  bool restart = false;
  try {
    const ConfigEdit edit = parse_config_edit(field, json_value);  // once: the viewer's config, then the run's
    apply_config_edit(state.config, edit);
    state.run.set_field(edit);
    restart = edit.restart;
  } catch (const std::exception& e) {
    report_error(state, e.what());
    return false;
  }
  if (record_undo) state.undo.record({field, before, field_value(state, field)});
  if (restart && state.run.has_session()) state.log.warning(field + " takes effect when the run is started again");
  state.banner_error.clear();  // e.g. the error of the value typed before this one
  return restart;
}

namespace {

// The Prompt panel's inputs that undo knows, by the name its edits carry.
std::string* prompt_input(PromptState& prompt, const std::string& field) {
  if (field == "prompt") return &prompt.text;
  if (field == "image_prompt") return &prompt.image;
  if (field == "target_mesh") return &prompt.target;
  return nullptr;
}

void apply_edit(AppState& state, const std::string& field, const std::string& value) {
  if (std::string* input = prompt_input(state.prompt, field)) {
    *input = value;
    apply_prompt(state, false);
  } else {
    edit_field(state, field, value, false);
  }
}

}  // namespace

void undo(AppState& state) {
  if (!state.undo.can_undo()) return;
  const FieldEdit e = state.undo.undo();
  apply_edit(state, e.field, e.before);
  state.log.info("undo: " + e.field);
}

void redo(AppState& state) {
  if (!state.undo.can_redo()) return;
  const FieldEdit e = state.undo.redo();
  apply_edit(state, e.field, e.after);
  state.log.info("redo: " + e.field);
}

fs::path run_folder(AppState& state) {
  if (state.run_folder.empty()) {
    const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
    const std::string stem = state.document ? fs::path(state.document->path).stem().string() : "run";
    // Runs started within one second must not share (and overwrite) a folder.
    const fs::path base = fs::path(state.settings.output_root) / (stem + "-" + stamp);
    fs::path folder = base;
    for (int n = 2; fs::exists(folder); ++n) folder = base.string() + "-" + std::to_string(n);
    state.run_folder = folder.string();
  }
  return state.run_folder;
}

Mesh current_mesh(const AppState& state, std::shared_ptr<const Snapshot> snapshot) {
  const auto snap = snapshot ? std::move(snapshot) : state.current_snapshot();
  if (!snap || !state.document) throw InputError("no mesh is open");
  Mesh mesh = from_tensors(snap->vertices, snap->faces, snap->ids, snap->colors);
  denormalize(mesh, state.document->transform);
  return mesh;
}

bool export_mesh(AppState& state, const fs::path& path) {
  try {
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
    save_mesh(current_mesh(state), path);
    state.log.info("saved " + fs::absolute(path).string());
    return true;
  } catch (const std::exception& e) {
    report_error(state, e.what());
    return false;
  }
}

fs::path iteration_path(AppState& state, const std::string& stem, const std::string& extension) {
  const auto snap = state.current_snapshot();
  char name[64];
  std::snprintf(name, sizeof name, "-it%06lld", static_cast<long long>(snap ? snap->iteration : 0));
  return fs::absolute(run_folder(state)) / (stem + name + extension);
}

std::vector<fs::path> export_iteration(AppState& state) {
  const auto snap = state.current_snapshot();
  std::vector<fs::path> paths;
  try {
    const Mesh mesh = current_mesh(state, snap);
    for (const char* extension : {".obj", ".ply", ".glb"}) paths.push_back(iteration_path(state, "mesh", extension));
    fs::create_directories(paths[0].parent_path());
    for (const fs::path& path : paths) save_mesh(mesh, path);
    state.log.info("saved iteration " + std::to_string(snap->iteration) + " as " + paths[0].string() + ", .ply and .glb");
    return paths;
  } catch (const std::exception& e) {
    report_error(state, e.what());
    return {};
  }
}

fs::path export_turntable(AppState& state) {
  const auto snap = state.current_snapshot();
  try {
    if (!snap || !state.document) throw InputError("no mesh is open");
    if (state.turntable.active()) throw InputError("a turntable is being written: wait for it or cancel it");
    const fs::path path = iteration_path(state, "turntable", ".gif");
    fs::create_directories(path.parent_path());
    state.turntable.start(snap->vertices, snap->faces, snap->colors, path);
    state.log.info("writing a turntable of iteration " + std::to_string(snap->iteration));
    return path;
  } catch (const std::exception& e) {
    report_error(state, e.what());
    return {};
  }
}

bool poll_turntable(AppState& state) {
  std::string error;
  fs::path path;
  if (!state.turntable.finished(&error, &path)) return false;
  if (error.empty())
    state.log.info("saved a turntable as " + path.string());
  else if (error == "cancelled")
    state.log.info("turntable cancelled: nothing written");
  else
    report_error(state, "turntable: " + error);
  return true;
}

bool write_run_folder(AppState& state) {
  if (!state.run.has_session()) {
    report_error(state, "start a run first: the run folder holds its outputs");
    return false;
  }
  try {
    const fs::path folder = fs::absolute(run_folder(state));
    state.written_iteration = state.run.write_outputs(folder);
    auto& written = state.folders_written;
    written.erase(std::remove(written.begin(), written.end(), folder), written.end());
    written.push_back(folder);  // the newest last
    prune_checkpoints(state);
    state.last_written = AppState::WrittenRun{folder, state.written_iteration};
    state.written_at = std::chrono::steady_clock::now();
    state.banner_error.clear();
    return true;
  } catch (const std::exception& e) {
    report_error(state, std::string("the run folder was not written: ") + e.what());
    return false;
  }
}

std::vector<fs::path> prune_checkpoints(AppState& state) {
  std::vector<fs::path> pruned;
  const auto& written = state.folders_written;
  for (std::size_t i = 0; i + kCheckpointsKept < written.size(); ++i) {
    std::error_code ec;
    if (fs::remove(written[i] / "checkpoint.pt", ec)) pruned.push_back(written[i]);
  }
  if (!pruned.empty()) {
    state.log.info("removed the checkpoints of " + std::to_string(pruned.size()) + " earlier run folder(s) of this "
                   "session; the newest " + std::to_string(kCheckpointsKept) + " keep theirs");
  }
  return pruned;
}

bool written_notice_shown(const AppState& state, std::chrono::steady_clock::time_point now) {
  return state.last_written && now - state.written_at < kNoticeSeconds;
}

bool open_folder(const fs::path& folder) {
  const std::string path = folder.string();
  char* argv[] = {const_cast<char*>("xdg-open"), const_cast<char*>(path.c_str()), nullptr};
  pid_t pid = 0;
  if (posix_spawnp(&pid, "xdg-open", nullptr, nullptr, argv, environ) != 0) return false;
  std::thread([pid] { waitpid(pid, nullptr, 0); }).detach();  // reaped off the frame loop
  return true;
}

bool has_unwritten_iterations(const AppState& state) {
  return state.run.has_session() && state.run.snapshot()->iteration > std::max<std::int64_t>(state.written_iteration, 0);
}

void reset_run(AppState& state) {
  if (save_before_ending(state, "resetting")) forget_run(state);
}

bool autosave_due(const AppState& state, std::chrono::steady_clock::time_point now) {
  const int minutes = state.settings.autosave_minutes;
  return minutes > 0 && has_unwritten_iterations(state) && now - state.written_at >= std::chrono::minutes(minutes);
}

bool autosave(AppState& state, std::chrono::steady_clock::time_point now) {
  if (!autosave_due(state, now)) return false;
  state.written_at = now;  // a failing folder is retried a period later, not every frame
  return write_run_folder(state);
}

void preview_remesh(AppState& state) {
  if (!state.document) return;
  try {
    RemeshReport report = preview_remesh(*state.document, state.config.remesh_options);
    state.log.info("remesh preview: " + std::to_string(report.splits.size()) + " splits, " +
                   std::to_string(report.collapses.size()) + " collapses, " + std::to_string(report.flips.size()) +
                   " flips");
    state.markers.clear();
    state.markers.add(0, std::move(report), state.display.fade_passes);
  } catch (const std::exception& e) {
    report_error(state, e.what());
  }
}

void update_markers(AppState& state, const Snapshot& snapshot) {
  if (snapshot.last_remesh_iteration <= 0) return;
  state.markers.add(snapshot.last_remesh_iteration, snapshot.last_remesh, state.display.fade_passes);
}

void frame_mesh(AppState& state) {
  // The bounding sphere of the shown mesh's box (snapshots live in the unit box).
  const auto snap = state.current_snapshot();
  if (!snap || snap->vertices.size(0) == 0) {
    return state.camera.frame(glm::vec3(0.0f), 0.5f * std::sqrt(3.0f), state.view_aspect);
  }
  const at::Tensor lo = std::get<0>(snap->vertices.min(0)), hi = std::get<0>(snap->vertices.max(0));
  const glm::vec3 min(lo[0].item<float>(), lo[1].item<float>(), lo[2].item<float>());
  const glm::vec3 max(hi[0].item<float>(), hi[1].item<float>(), hi[2].item<float>());
  state.camera.frame(0.5f * (min + max), 0.5f * glm::length(max - min), state.view_aspect);
}

void optimizer_view(AppState& state) {
  state.camera.target = glm::vec3(0.0f);
  state.camera.look_from(static_cast<float>(state.config.center_azim_deg),
                         static_cast<float>(state.config.center_elev_deg));
  state.camera.distance = static_cast<float>(state.config.radius);
  state.camera.fov_y_deg = 60.0f;  // the engine's PerspectiveOptions default
}

void shutdown(AppState& state) {
  if (has_unwritten_iterations(state)) write_run_folder(state);
  state.run.reset();
  // Where the work went, on the terminal that launched the viewer.
  for (const fs::path& folder : state.folders_written) std::printf("textr3mesh: run written to %s\n", folder.c_str());
  if (!state.options.persist) return;
  try {
    save_settings(state.settings, state.options.settings_dir / "settings.json");
  } catch (const std::exception& e) {
    state.log.error(std::string("settings not saved: ") + e.what());
  }
}

}  // namespace r3m::viewer
