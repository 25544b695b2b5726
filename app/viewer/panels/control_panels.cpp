// Prompt, Mesh, Run and Export panels: the left column's workflow.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "actions.h"
#include "panels/panels.h"
#include "r3m/core/memory.h"
#include "r3m/stylize/guidance_factory.h"
#include "r3m/stylize/run_estimate.h"

namespace r3m::viewer {

namespace {

// The whole path on hover: a narrow field shows only its start.
void path_tooltip(const std::string& path) {
  if (!path.empty() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", path.c_str());
}

}  // namespace

std::string name_first(const std::string& path) {
  const std::filesystem::path p(path);
  return p.filename().string() + "   " + p.parent_path().string();
}

bool path_input(const char* label, const char* hint, std::string& path, ImGuiInputTextFlags flags) {
  // ImGui cannot right-align an input, and the start of a long path is the
  // least telling part: until clicked, the field shows "name   folder".
  enum Mode { kShown, kFocusNext, kEditing };
  ImGuiStorage& storage = *ImGui::GetStateStorage();
  const ImGuiID mode_id = ImGui::GetID(label);
  const int mode = storage.GetInt(mode_id, kShown);
  if (mode == kShown && !path.empty()) {
    std::string shown = name_first(path);
    ImGui::InputText((std::string(label) + "##shown").c_str(), &shown, ImGuiInputTextFlags_ReadOnly);
    path_tooltip(path);
    if (ImGui::IsItemActivated()) storage.SetInt(mode_id, kFocusNext);
    return false;
  }
  if (mode == kFocusNext) {
    ImGui::SetKeyboardFocusHere();  // the click meant the editable field: it takes the focus
    storage.SetInt(mode_id, kEditing);
  }
  const bool entered = ImGui::InputTextWithHint(label, hint, &path, flags);
  path_tooltip(path);
  if (ImGui::IsItemDeactivated()) storage.SetInt(mode_id, kShown);
  return entered;
}

namespace {

void help_marker(const char* text) {
  ImGui::SameLine();
  ImGui::TextDisabled("(?)");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

// A button that is greyed out and inert when `enabled` is false; hovering
// it then says `why_disabled`, so a grey button is never a riddle.
bool button(const char* label, bool enabled, const char* why_disabled) {
  if (!enabled) ImGui::BeginDisabled();
  const bool pressed = ImGui::Button(label);
  if (!enabled) ImGui::EndDisabled();
  if (!enabled && ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) ImGui::SetTooltip("%s", why_disabled);
  return pressed && enabled;
}

}  // namespace

void PromptPanel::Draw(AppState& state) {
  PromptState& p = state.prompt;
  ImGui::TextUnformatted("Prompt (one per line)");
  ImGui::InputTextMultiline("##prompt", &p.text, ImVec2(-1, ImGui::GetTextLineHeight() * 3.5f));
  const bool ctrl_enter =
      ImGui::IsItemFocused() && ImGui::GetIO().KeyCtrl && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Enter));
  // Room for the label, the browse button and the help marker beside each path.
  const ImGuiStyle& style = ImGui::GetStyle();
  const float beside = ImGui::CalcTextSize("Target...(?)").x + 2 * style.FramePadding.x + 3 * style.ItemSpacing.x;
  const float path_width = std::max(ImGui::GetContentRegionAvail().x - beside, 60.0f);
  ImGui::SetNextItemWidth(path_width);
  path_input("Image", "image prompt (PNG/JPEG)", p.image);
  ImGui::SameLine();
  if (ImGui::SmallButton("...##image")) state.pending_browse = BrowseFor::Image;
  ImGui::SetNextItemWidth(path_width);
  path_input("Target", "target mesh (no CLIP)", p.target);
  ImGui::SameLine();
  if (ImGui::SmallButton("...##target")) state.pending_browse = BrowseFor::Target;
  help_marker("Inverse-rendering guidance towards another mesh: works without CLIP weights.");
  const bool running = state.run.has_session();
  if (ImGui::Button(running ? "Apply to run" : "Apply") || ctrl_enter) apply_prompt(state);
  ImGui::SameLine();
  // One status line beside Apply (no row appears or vanishes under the cursor).
  const ImVec4 amber(1.0f, 0.75f, 0.3f, 1.0f);
  if (running && p.edited()) {
    ImGui::TextColored(amber, "edited, not applied");
  } else if (usable_guidance(state).prompts_ignored) {
    ImGui::TextColored(amber, "prompt ignored: no CLIP");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("No CLIP weights: the target mesh guides alone. Download ViT-B/32 (banner) to use the prompt.");
  } else {
    ImGui::TextDisabled(running ? "the run uses these" : "used when the run starts");
  }
  // Always drawn (disabled while empty): the first Start adds no row that pushes the panels below down.
  if (p.history.empty()) ImGui::BeginDisabled();
  const bool history_open = ImGui::TreeNode("History");
  if (p.history.empty()) ImGui::EndDisabled();
  if (history_open) {
    for (std::size_t i = 0; i < p.history.size() && i < 10; ++i) {
      ImGui::PushID(static_cast<int>(i));
      if (ImGui::Selectable(p.history[i].c_str())) p.text = p.history[i];
      ImGui::PopID();
    }
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("CLIP model")) {
    ImGui::InputTextWithHint("Weights", "default: fetch-model cache", &state.settings.model);
    ImGui::InputTextWithHint("Vocab", "default: fetch-model cache", &state.settings.vocab);
    ImGui::TextDisabled("%s", clip_paths(run_config(state)).weights.string().c_str());
    ImGui::TreePop();
  }
}

void MeshPanel::Draw(AppState& state) {
  const ImGuiStyle& style = ImGui::GetStyle();
  const float buttons = ImGui::CalcTextSize("OpenBrowse...").x + 4 * style.FramePadding.x + 2 * style.ItemSpacing.x;
  ImGui::SetNextItemWidth(std::max(ImGui::GetContentRegionAvail().x - buttons, 60.0f));
  const bool enter = path_input("##path", "mesh path (.obj .ply .off .stl)", state.mesh_path_input,
                                ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if (ImGui::Button("Open") || enter) open_mesh(state, state.mesh_path_input);
  ImGui::SameLine();
  if (ImGui::Button("Browse...")) state.pending_browse = BrowseFor::Mesh;
  ImGui::TextDisabled("or drop a mesh file onto the window");
  ImGui::Checkbox("Lenient read", &state.settings.lenient_read);
  help_marker(
      "Accept recoverable file defects (lone CR line ends, unknown OBJ directives, faces with under 3 corners, "
      "an ascii STL without endsolid, data after the last element) and list each below. Applies to the next "
      "open.");
  if (state.settings.recent_meshes.empty()) ImGui::BeginDisabled();  // a stable row, as History
  const bool recent_open = ImGui::TreeNode("Recent");
  if (state.settings.recent_meshes.empty()) ImGui::EndDisabled();
  if (recent_open) {
    for (const std::string& recent : state.settings.recent_meshes) {
      if (ImGui::Selectable(name_first(recent).c_str())) {
        state.pending_open = recent;  // not now: open_mesh edits the list being drawn
      }
      path_tooltip(recent);
    }
    ImGui::TreePop();
  }
  if (!state.document) return;
  const MeshStats& s = state.document->stats;
  ImGui::TextUnformatted(name_first(state.document->path).c_str());
  path_tooltip(state.document->path);
  ImGui::Text("%zu vertices, %zu faces, %zu components", s.vertices, s.faces, s.components);
  ImGui::Text("%s, genus %ld, %zu boundary loops", s.manifold ? "manifold" : "non-manifold", s.genus, s.boundary_loops);
  ImGui::Text("edge length %.4f .. %.4f (unit box)", s.edge_length.min, s.edge_length.max);
  if (!state.document->load_report.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.8f, 0.35f, 1.0f));
    ImGui::TextWrapped("read with findings: %s", state.document->load_report.c_str());
    ImGui::PopStyleColor();
  }
  if (button("Preview remesh pass", !state.run.has_session(), "a run is open: Reset it first")) preview_remesh(state);
  help_marker("Markers where one remesh pass would split, collapse and flip the input.");
}

namespace {

void draw_progress(AppState& state) {
  const auto snap = state.current_snapshot();
  const int64_t iteration = snap ? snap->iteration : 0;
  const int64_t total = state.run.has_session() ? state.run.session()->config().iterations : state.config.iterations;
  const double rate = state.run.iterations_per_second();
  char overlay[96];
  std::snprintf(overlay, sizeof overlay, "%lld / %lld", static_cast<long long>(iteration),
                static_cast<long long>(total));
  ImGui::ProgressBar(total > 0 ? static_cast<float>(iteration) / static_cast<float>(total) : 0.0f, ImVec2(-1, 0),
                     overlay);
  const std::size_t vertices = snap ? static_cast<std::size_t>(snap->vertices.size(0)) : 0;
  if (rate > 0) {
    ImGui::Text("%.2f it/s  ETA %.0f s  %zu vertices", rate, static_cast<double>(total - iteration) / rate, vertices);
  } else {
    ImGui::Text("%s  %zu vertices", phase_name(state.run.phase()), vertices);
  }
  // Every row is there before the run too (placeholders): Start moves nothing below.
  if (snap && !snap->history.empty()) {
    ImGui::Text("loss %.4f", snap->history.back().loss);
  } else {
    ImGui::TextDisabled("loss -");
  }
  const bool budgeted = snap && snap->vertex_budget > 0;
  char budget[96] = "vertex budget: set when the run starts";
  if (budgeted) {
    std::snprintf(budget, sizeof budget, "%zu / %zu vertices (input %zu)", vertices, snap->vertex_budget,
                  snap->input_vertices);
  }
  const float used = budgeted ? static_cast<float>(vertices) / static_cast<float>(snap->vertex_budget) : 0.0f;
  ImGui::ProgressBar(std::min(used, 1.0f), ImVec2(-1, 0), budget);
  help_marker("Vertex budget: remesh_options.budget_factor x the input's vertices, capped by max_vertices.");
  if (state.run.has_session()) {  // the precision that runs (auto resolved), and the preset
    const StylizeConfig running = state.run.session()->config();
    ImGui::TextDisabled("precision %s%s", precision_name(running.precision), running.draft ? "  draft" : "");
  } else {
    ImGui::TextDisabled("precision: when the run starts");
  }
}

// "42 s", "19 min", "2.3 h".
std::string duration(double seconds) {
  char text[32];
  if (seconds < 120) std::snprintf(text, sizeof text, "%.0f s", seconds);
  else if (seconds < 7200) std::snprintf(text, sizeof text, "%.0f min", seconds / 60);
  else std::snprintf(text, sizeof text, "%.1f h", seconds / 3600);
  return text;
}

// The estimate of the run Start would begin (nullopt while it is measured,
// or without a mesh or guidance); during a run, the one made before it.
std::optional<RunEstimate> pre_start_estimate(AppState& state) {
  if (state.run.has_session()) return state.estimate;
  state.estimate.reset();
  if (!state.document || !state.options.estimate_cost) return std::nullopt;
  const UsableGuidance guidance = usable_guidance(state);
  if (!guidance.error.empty()) return std::nullopt;
  const auto calibration = state.run.calibration(guidance.config);
  if (!calibration) return std::nullopt;
  const TriMesh& input = state.document->input.tri();
  const MemoryRoom room = memory_room();
  state.estimate = estimate_run(guidance.config, input.n_vertices(), input.n_edges(), calibration->cost,
                                calibration->footprint, &room);
  return state.estimate;
}

// Two lines before Start: where the mesh goes and what it costs.
void draw_estimate(AppState& state, const std::optional<RunEstimate>& e) {
  if (!e) {
    ImGui::TextDisabled(state.run.has_session()     ? "estimate: none was ready at Start"
                        : state.run.calibrating() ? "estimating the cost on this machine..."
                                                  : "estimate: open a mesh and choose guidance");
    ImGui::TextDisabled(" ");
    return;
  }
  ImGui::Text("%s%zu -> at most %zu vertices%s", state.run.has_session() ? "estimated: " : "", e->input_vertices,
              e->final_vertices, e->memory_capped ? " (memory cap)" : "");
  ImGui::Text("%.2f -> %.2f s/it  ETA %s  %s", e->first_seconds, e->final_seconds, duration(e->total_seconds).c_str(),
              describe_mib(e->memory.resident).c_str());
  help_marker("Measured here: two iterations of this config on icospheres of 2,562 and 40,962 vertices give a cost "
              "per iteration and per vertex. Each remesh pass grows the mesh by at most growth_per_pass up to the "
              "vertex budget (and what memory allows); the ETA adds every iteration at its size. Memory: "
              "docs/memory.md.");
}

// The confirmation a long or too large run asks for, with cheaper choices.
void draw_long_run_popup(AppState& state, const RunEstimate& e) {
  if (!ImGui::BeginPopupModal("Long run", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("This run takes about %s and needs %s at %zu vertices.", duration(e.total_seconds).c_str(),
              describe_mib(e.memory.resident).c_str(), e.final_vertices);
  ImGui::Text("Past %s or the free memory (%s), Start asks first.", duration(kLongRunSeconds).c_str(),
              describe_mib(memory_room().resident).c_str());
  if (ImGui::Button("Start anyway")) {
    ImGui::CloseCurrentPopup();
    start_run(state);
  }
  ImGui::SameLine();
  if (ImGui::Button("Draft preset")) {  // at most 2 views per set
    state.config.draft = true;
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Budget 2x input")) {
    state.config.remesh_options.budget_factor = 2.0f;
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

}  // namespace

void RunPanel::Draw(AppState& state) {
  const RunPhase phase = state.run.phase();
  const bool idle = phase == RunPhase::Idle || phase == RunPhase::Finished || phase == RunPhase::Stopped;
  const std::optional<RunEstimate> estimate = pre_start_estimate(state);
  if (button(phase == RunPhase::Idle ? "Start" : "Restart", phase != RunPhase::Starting, "the run is starting"))
    request_start(state);
  if (state.confirm_start) {
    ImGui::OpenPopup("Long run");
    confirming_ = *state.confirm_start;
    state.confirm_start.reset();
  }
  draw_long_run_popup(state, confirming_);
  ImGui::SameLine();
  if (phase == RunPhase::Running) {
    if (ImGui::Button("Pause")) state.run.pause();
  } else if (button("Resume", phase == RunPhase::Paused || phase == RunPhase::Stopped || run_extendable(state),
                    phase == RunPhase::Finished ? "the run is finished: raise Iterations to go on" : "no paused run")) {
    state.run.resume();
  }
  ImGui::SameLine();
  if (button("Step", state.run.has_session() && phase != RunPhase::Finished,
             phase == RunPhase::Finished ? "the run is finished" : "no run yet: Start one"))
    state.run.step_once();
  ImGui::SameLine();
  if (button("Stop", phase == RunPhase::Running || phase == RunPhase::Paused, "no run in progress")) state.run.stop();
  ImGui::SameLine();
  if (button("Reset", state.run.has_session() && idle,
             state.run.has_session() ? "Stop the run first" : "no run to reset"))
    reset_run(state);
  draw_estimate(state, estimate);
  draw_progress(state);
}

namespace {

// The Turntable GIF button, or while one renders its progress and Cancel.
void draw_turntable_row(AppState& state, bool has_mesh) {
  TurntableExport& job = state.turntable;
  if (!job.active()) {
    if (button("Turntable GIF", has_mesh, "open a mesh first")) export_turntable(state);
    help_marker("The shown iteration from 36 azimuths as turntable-itNNNNNN.gif (as render --turntable 36), "
                "rendered in the background.");
    return;
  }
  const std::int64_t done = job.frames_done(), total = std::max<std::int64_t>(job.frames_total(), 1);
  const std::string label =
      done < total ? std::to_string(done) + "/" + std::to_string(total) + " frames" : "writing the GIF";
  ImGui::ProgressBar(static_cast<float>(done) / static_cast<float>(total), ImVec2(160, 0), label.c_str());
  ImGui::SameLine();
  if (ImGui::Button("Cancel##turntable")) job.cancel();
  help_marker("Stops rendering the turntable; nothing is written. Once the GIF is being encoded it completes.");
}

}  // namespace

void ExportPanel::Draw(AppState& state) {
  path_input("Folder", "new folder below output root", state.run_folder);
  path_input("Output root", "", state.settings.output_root);
  const bool has_mesh = state.document != nullptr;
  if (button("Save mesh", has_mesh, "open a mesh first")) export_iteration(state);
  help_marker("The shown iteration as mesh-itNNNNNN.obj, .ply and .glb (glTF 2.0), all from one snapshot; earlier saves stay.");
  ImGui::SameLine();
  if (ImGui::Button("Screenshot")) state.pending_screenshot = iteration_path(state, "screenshot", ".png");
  ImGui::SameLine();
  if (button("Viewport PNG", has_mesh, "open a mesh first"))
    state.pending_viewport_png = iteration_path(state, "viewport", ".png");
  help_marker("The mesh alone, without panels, on a transparent background: viewport-itNNNNNN.png.");
  draw_turntable_row(state, has_mesh);
  if (button("Write run folder", state.run.has_session(), "no run yet: Start one")) write_run_folder(state);
  help_marker(
      "Writes meshes, config, log, renders and a checkpoint after the iteration in flight; the run goes on. "
      "Opening a mesh, Restart, Reset and closing the window write it first too.");
  ImGui::SetNextItemWidth(120);
  if (ImGui::InputInt("Autosave (min)", &state.settings.autosave_minutes))
    state.settings.autosave_minutes = std::clamp(state.settings.autosave_minutes, 0, 24 * 60);
  help_marker("A live run's folder is rewritten this often; 0 turns autosave off.");
  if (state.written_iteration >= 0) ImGui::TextDisabled("folder holds iteration %lld", static_cast<long long>(state.written_iteration));
  ImGui::TextDisabled("checkpoints: this session's newest %zu run folders", kCheckpointsKept);
  help_marker(
      "Each write removes checkpoint.pt (the state Resume needs) from the older run folders this session "
      "wrote; their meshes, config, log and renders stay. Folders of other sessions are never touched.");
}

}  // namespace r3m::viewer
