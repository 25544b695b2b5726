#pragma once
/// The viewer's panels: each a struct with Draw() over the one AppState.
/// They read state, draw widgets and call actions.h; none owns run state.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <imgui.h>
#include <nlohmann/json_fwd.hpp>

#include "app_state.h"
#include "gl/imgui_renderer.h"
#include "r3m/stylize/config_fields.h"

namespace r3m::viewer {

/// Text prompt(s), image prompt, target mesh, CLIP files; history.
struct PromptPanel {
  void Draw(AppState& state);
};

/// Open by path, recent files, drop hint, mesh info, remesh preview.
struct MeshPanel {
  void Draw(AppState& state);
};

/// Start, pause/resume, single step, stop, reset; the pre-Start estimate; progress.
struct RunPanel {
  void Draw(AppState& state);
  RunEstimate confirming_;  ///< what the open "Long run" confirmation shows
};

/// Surface, base mesh, wireframe, ghost, heatmap settings and legend, markers.
struct DisplayPanel {
  void Draw(AppState& state);
  /// The latest heatmap range actually used (auto or manual, in values), for the legend.
  float shown_min = 0.0f, shown_max = 1.0f;
  bool shown_log = false;  ///< the colours follow log10 (DisplaySettings::log_scale and all values positive)
  /// Markers drawn after thinning, of how many.
  std::size_t shown_markers = 0, total_markers = 0;

 private:
  void draw_heatmap_settings(DisplaySettings& d);
  void draw_marker_settings(AppState& state);
};

/// Every StylizeConfig field, applied live (typed values on Enter or focus
/// loss); restart-only fields marked, with a Restart button once edited away from the run.
struct HyperparametersPanel {
  void Draw(AppState& state);
  /// Where a field's widget was last drawn (screen points; -1 if never);
  /// "##apply unusual" is the Apply button of the unusual-value question.
  ImVec2 widget_center(const std::string& field) const;
  /// A valid value outside the field's usual range (FieldRange), typed and
  /// waiting for the user's Apply or Cancel.
  struct UnusualEdit {
    std::string field, value;  ///< name and JSON value
    FieldRange range;          ///< the usual range it is outside of
  };
  const std::optional<UnusualEdit>& asking() const { return asking_; }

 private:
  void apply_or_ask(AppState& state, const ConfigFieldInfo& info, const nlohmann::json& value, bool record_undo);
  void draw_unusual_popup(AppState& state);
  void field(AppState& state, const ConfigFieldInfo& info, const std::string& current, const std::string& running);
  void restart_note(AppState& state, const std::string& current, const std::string& running);
  // One button per preset (apply_preset): each field it changes is an edit, as if typed.
  void preset_buttons(AppState& state);
  std::vector<ConfigFieldInfo> fields_;  // config_fields() less the guidance inputs, filled on the first Draw
  std::string before_;  // JSON value when the active widget was grabbed (one undo step per drag)
  std::map<std::string, std::string> typed_;  // text typed into a field, applied when it loses focus
  std::map<std::string, ImVec2> centers_;
  bool restart_requested_ = false;
  std::optional<UnusualEdit> asking_;
};

/// Loss per term, E_a and vertex count over the iterations.
struct PlotsPanel {
  void Draw(AppState& state);
};

/// The last full-set CLIP renders as thumbnails.
struct ViewsPanel {
  explicit ViewsPanel(ImGuiRenderer& renderer) : renderer_(renderer) {}
  ~ViewsPanel();
  ViewsPanel(const ViewsPanel&) = delete;
  ViewsPanel& operator=(const ViewsPanel&) = delete;
  void Draw(AppState& state);

 private:
  void refresh(std::shared_ptr<const Snapshot> snapshot);
  ImGuiRenderer& renderer_;
  std::vector<ImTextureID> textures_;
  std::shared_ptr<const Snapshot> shown_;  // the snapshot the textures hold
  int size_ = 0;
};

/// OBJ/PLY/GLB of the current mesh, PNG screenshot, the run folder.
struct ExportPanel {
  void Draw(AppState& state);
};

/// Messages of the app, the run and downloads (events only: iterations are
/// in the plots); its height is the user's, warnings and errors can be shown alone.
struct LogPanel {
  void Draw(AppState& state);
  float height() const { return height_; }
  /// Where the resize bar was last drawn (window points).
  ImVec2 resize_bar() const { return bar_center_; }

 private:
  ImVec2 bar_center_{-1, -1};
  std::size_t seen_version_ = 0;
  float height_ = 220.0f;
  float drag_start_height_ = 220.0f;  ///< height_ when the resize bar was grabbed
  bool show_info_ = true;
};

/// The centre of the last item drawn (window points): where a test clicks it.
inline ImVec2 last_item_center() {
  return ImVec2(0.5f * (ImGui::GetItemRectMin().x + ImGui::GetItemRectMax().x),
                0.5f * (ImGui::GetItemRectMin().y + ImGui::GetItemRectMax().y));
}

/// "name   folder": a path with its file name first, which a cut-off field still shows.
std::string name_first(const std::string& path);

/// A path field: shows name_first(path) until clicked, then the editable
/// path; the full path on hover. Returns what InputText returns (with
/// ImGuiInputTextFlags_EnterReturnsTrue: Enter).
bool path_input(const char* label, const char* hint, std::string& path, ImGuiInputTextFlags flags = 0);

/// Draws a colormap bar of the given size at the cursor with min/max labels
/// (values; `log`: the colours between them follow log10, and it says so).
void draw_colormap_legend(Colormap map, float min, float max, ImVec2 size, bool log);

}  // namespace r3m::viewer
