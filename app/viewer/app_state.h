#pragma once
/// Everything the panels read and edit: one AppState per viewer. Panels and
/// the viewport only change it through the actions in actions.h, which the
/// tests drive without a window.
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "document.h"
#include "gl/mesh_renderer.h"
#include "log_buffer.h"
#include "model_download.h"
#include "turntable_export.h"
#include "orbit_camera.h"
#include "run_controller.h"
#include "settings.h"
#include "undo_stack.h"

namespace r3m::viewer {

/// Which per-vertex density quantity the heatmap shows.
enum class HeatQuantity { MeanLength, Complexity, Ratio, TargetLength, RelativeLength };
constexpr const char* kHeatQuantityNames[] = {"l (mean edge length)", "K (complexity)", "Kbar/K (ratio)",
                                              "target edge length", "l / target (>4/3 splits)"};
constexpr int kHeatQuantityCount = 5;

struct DisplaySettings {
  Surface surface = Surface::Colors;
  bool base_mesh = false;  ///< show M (undisplaced) instead of the stylized mesh
  bool wireframe = false;
  bool ghost = false;  ///< the input mesh, translucent
  bool split = false;  ///< input | output side by side, one camera
  bool markers = true;
  bool show_splits = true, show_collapses = true, show_flips = true;
  int fade_passes = 3;  ///< markers of this many passes, older ones fainter
  float marker_size = 5.0f;
  int max_markers = 4000;  ///< more are thinned to one per grid cell (software GL draws each)
  HeatQuantity quantity = HeatQuantity::Ratio;
  Colormap colormap = Colormap::Viridis;
  bool auto_range = true;  ///< 2nd-98th percentile of the finite values
  /// Colours by log10 while every value is positive: l, K and Kbar/K span
  /// decades (Kbar/K 0.37-48 on the horse), and a linear scale shows one colour.
  bool log_scale = true;
  float range_min = 0.0f, range_max = 2.0f;
  /// Cull the hidden side of closed meshes (DrawOptions::cull_closed): the same
  /// picture; off only to compare frame times.
  bool cull_closed = true;
};

/// Markers of the last few remesh passes, newest last.
struct MarkerHistory {
  std::deque<std::pair<int64_t, RemeshReport>> passes;  ///< (iteration, report)
  void add(int64_t iteration, RemeshReport report, std::size_t keep);
  void clear() { passes.clear(); }
};

struct PromptState {
  std::string text;                  ///< one prompt per line
  std::string image;                 ///< image prompt path
  std::string target;                ///< target mesh path (guidance without CLIP)
  std::vector<std::string> history;  ///< applied prompts, newest first
  /// What the live run was last given (Start or Apply): text, image, target.
  std::string applied_text, applied_image, applied_target;
  bool edited() const { return text != applied_text || image != applied_image || target != applied_target; }
  void mark_applied() {
    applied_text = text;
    applied_image = image;
    applied_target = target;
  }
};

/// Which field the file browser fills: the mesh to open, the target mesh, the image prompt.
enum class BrowseFor { Nothing, Mesh, Target, Image };

/// How the viewer was opened (from the command line).
struct AppOptions {
  std::filesystem::path settings_dir;  ///< settings.json and imgui.ini
  bool persist = true;                 ///< write settings on exit (off for screenshots)
  bool estimate_cost = true;           ///< calibrate the pre-Start estimate (seconds of CPU; off in UI tests)
};

struct AppState {
  explicit AppState(AppOptions opts) : options(std::move(opts)), run(log) {}

  AppOptions options;
  AppSettings settings;
  LogBuffer log;
  RunController run;
  ModelDownload download;
  TurntableExport turntable;  ///< the Export panel's GIF, rendered off the frame loop
  std::shared_ptr<Document> document;  ///< shared: the viewer holds what its GPU buffers show
  StylizeConfig config;                ///< the next run's config; live edits also go to the session
  PromptState prompt;
  DisplaySettings display;
  OrbitCamera camera;
  float view_aspect = 1.0f;  ///< width / height of the viewport the camera draws (one half in split view)
  MarkerHistory markers;
  UndoStack undo;
  std::optional<RunEstimate> estimate;        ///< the Run panel's latest pre-Start estimate, kept through the run
  std::optional<RunEstimate> confirm_start;  ///< Start asked, with this estimate: the Run panel opens its confirmation
  std::string banner_error;                  ///< the latest error, shown until dismissed
  std::string mesh_path_input;               ///< the Mesh panel's path field
  std::string run_folder;                    ///< where exports go ("" = a new one below output_root)
  std::int64_t written_iteration = -1;       ///< the iteration the run folder holds (-1 = none)
  std::vector<std::filesystem::path> folders_written;  ///< this session's run folders, latest write last: printed on exit
  std::chrono::steady_clock::time_point written_at = std::chrono::steady_clock::now();
  /// The last write of a run folder, kept when the run is forgotten: the
  /// viewport says where it went until written_at + kNoticeSeconds.
  struct WrittenRun {
    std::filesystem::path folder;
    std::int64_t iteration = -1;
  };
  std::optional<WrittenRun> last_written;
  std::string pending_open;                  ///< a dropped file, opened next frame
  BrowseFor pending_browse = BrowseFor::Nothing;  ///< a panel asked for the file browser (the viewer draws it)
  std::filesystem::path pending_screenshot;  ///< written after the next frame
  std::filesystem::path pending_viewport_png;  ///< the viewport alone, transparent background, at the next frame
  bool quit_requested = false;
  bool closing = false;  ///< the window is closing: the run is stopping to write its outputs

  /// What the viewport shows: the run's latest snapshot, else the input's.
  std::shared_ptr<const Snapshot> current_snapshot() const;
};

}  // namespace r3m::viewer
