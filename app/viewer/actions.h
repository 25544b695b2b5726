#pragma once
/// What the user can do, as functions over AppState: the panels call them,
/// the tests call them without a window. None blocks on the optimizer except
/// where the name says so (writing a run folder, shutting down).
#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include "app_state.h"

namespace r3m::viewer {

/// Shows an error in the banner and the log.
void report_error(AppState& state, const std::string& message);

/// Opens a mesh; a run with unwritten iterations is written first (and the
/// mesh not opened if that fails). False and a banner on bad input.
bool open_mesh(AppState& state, const std::string& path);

/// The config a run starts with: the edited config plus the Prompt panel.
StylizeConfig run_config(const AppState& state);
/// Whether CLIP files are needed but missing (the download banner).
bool clip_missing(const AppState& state);

/// The guidance Start and Apply use, by one rule: prompts need CLIP
/// weights; without them a target mesh guides alone and the prompts are
/// ignored (prompts_ignored, shown in the Prompt panel). `error` says what
/// is missing when nothing can guide.
struct UsableGuidance {
  StylizeConfig config;
  std::string error;
  bool prompts_ignored = false;
};
UsableGuidance usable_guidance(const AppState& state);

/// Starts a run; a run with unwritten iterations is written first.
void start_run(AppState& state);

/// Past an hour (kLongRunSeconds) or the free memory, Start asks first.
constexpr double kLongRunSeconds = 3600;
bool start_needs_confirmation(const RunEstimate& estimate, const MemoryRoom& room);
/// The Start button: start_run, or (a new run whose pre-Start estimate
/// needs it) the Run panel's confirmation of that estimate (AppState::confirm_start).
void request_start(AppState& state);
/// A finished run continues (Resume) once the iteration budget is raised.
bool run_extendable(const AppState& state);
/// The Space key: Start when no run is open, Pause while running, Resume
/// when paused, stopped or extendable; nothing otherwise.
void toggle_run(AppState& state);
/// Drops the run after writing its unwritten iterations (Reset).
void reset_run(AppState& state);
/// Applies the Prompt panel to the running session (new guidance).
void apply_prompt(AppState& state, bool record_undo = true);

/// Sets a hyperparameter from JSON in the config and the live session;
/// records it for undo. Returns whether it needs a restart; on a bad value
/// the banner says why and nothing changes.
bool edit_field(AppState& state, const std::string& field, const std::string& json_value, bool record_undo = true);
/// The field's current JSON value in state.config.
std::string field_value(const AppState& state, const std::string& field);
/// Every field's JSON value by dotted name, from one serialization of the
/// config (what a panel drawing all fields each frame wants).
std::map<std::string, std::string> field_values(const AppState& state);
std::map<std::string, std::string> config_values(const StylizeConfig& config);
void undo(AppState& state);
void redo(AppState& state);

/// The export folder (named <mesh>-<date-time> below output_root if unset).
std::filesystem::path run_folder(AppState& state);
/// The stylized mesh of a snapshot (default: the current one), in input coordinates.
Mesh current_mesh(const AppState& state, std::shared_ptr<const Snapshot> snapshot = nullptr);
/// OBJ, PLY or GLB by extension, atomically; errors go to the banner.
bool export_mesh(AppState& state, const std::filesystem::path& path);
/// The current snapshot as <run folder>/mesh-it<iteration>.obj, .ply and
/// .glb, all from that one snapshot; earlier exports stay. The paths written
/// (none on error: the banner says why).
std::vector<std::filesystem::path> export_iteration(AppState& state);
/// Starts writing the current snapshot as <run folder>/turntable-it<iteration>.gif
/// (36 frames around the up axis at 256 pixels) on a background thread. The
/// path it will write ("" on error or while another export runs: the banner says why).
std::filesystem::path export_turntable(AppState& state);
/// Once per frame: logs a finished turntable (or its error; a cancel is one log line).
/// True when one ended.
bool poll_turntable(AppState& state);
/// <run folder>/<stem>-it<iteration of the current snapshot>.<extension>.
std::filesystem::path iteration_path(AppState& state, const std::string& stem, const std::string& extension);
/// Writes the run's outputs and checkpoint into run_folder(); the run goes
/// on (this blocks for the iteration in flight).
bool write_run_folder(AppState& state);
/// A session keeps the checkpoints (8 MB each at the defaults) of its newest
/// run folders only: each write removes checkpoint.pt from the folders the
/// session wrote before these, whose runs it has moved on from (meshes,
/// config, log and renders stay). Returns the folders pruned.
constexpr std::size_t kCheckpointsKept = 3;
std::vector<std::filesystem::path> prune_checkpoints(AppState& state);
/// How long the viewport shows where a write went (with Open folder, Copy path).
constexpr std::chrono::seconds kNoticeSeconds{8};
bool written_notice_shown(const AppState& state,
                          std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
/// Opens `folder` in the desktop's file manager (xdg-open, detached); false when it cannot start.
bool open_folder(const std::filesystem::path& folder);
/// Whether the run has iterations its folder does not hold yet.
bool has_unwritten_iterations(const AppState& state);
/// Whether the run has unwritten iterations and its folder was last written
/// (or tried) settings.autosave_minutes ago.
bool autosave_due(const AppState& state,
                  std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
/// Once per frame: writes the run folder when autosave_due. Returns whether it wrote.
bool autosave(AppState& state, std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());

/// Markers of one remesh pass of the input (before any run).
void preview_remesh(AppState& state);
/// Takes the new snapshot's remesh pass into the marker history.
void update_markers(AppState& state, const Snapshot& snapshot);

void frame_mesh(AppState& state);
/// The camera of the optimizer's front views (config center and radius).
void optimizer_view(AppState& state);

/// Window closing: stops a run and writes its outputs (if it ran), saves settings.
void shutdown(AppState& state);

}  // namespace r3m::viewer
