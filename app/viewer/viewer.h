#pragma once
/// One viewer frame over an AppState, for any GL context: polls the run,
/// uploads a new snapshot to the GPU, draws the panels and the viewport.
/// The platform layer (GLFW window or OSMesa) creates the ImGui context,
/// fills its io for the frame, then calls frame().
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "app_state.h"
#include "gl/gl_api.h"
#include "gl/imgui_renderer.h"
#include "gl/mesh_renderer.h"
#include "panels/file_browser.h"
#include "panels/panels.h"
#include "pick.h"

namespace r3m::viewer {

/// The per-vertex scalar of a snapshot that the heatmap shows.
std::vector<float> heat_values(const Snapshot& snapshot, HeatQuantity quantity);
/// log10 of each value when all of them are positive (NaN aside), else none:
/// the heatmap's log scale. Returns whether it took the logs.
bool take_log10(std::vector<float>& values);
/// The 2nd and 98th percentile of the finite values (a robust auto range).
std::pair<float, float> robust_range(const std::vector<float>& values);
/// Where markers sit: the shown (stylized) position of each vertex id. A
/// vertex missing here (removed since, or the base mesh is shown) keeps the
/// base-mesh position its record holds.
using MarkerAnchors = std::unordered_map<VertexId, glm::vec3>;
MarkerAnchors marker_anchors(const Snapshot& snapshot);

/// Markers of the history, colored by kind, fading with age.
std::vector<Marker> build_markers(const MarkerHistory& history, const DisplaySettings& display,
                                  const MarkerAnchors& anchors = {});

/// At most `max_markers` of `markers`, spread over space: one per cell of
/// the coarsest-needed grid over their bounding box, newest first (the last
/// marker of a cell wins). Fewer already: returned unchanged.
std::vector<Marker> thin_markers(std::vector<Marker> markers, std::size_t max_markers);

/// The width a side column is drawn at (points): `stored` (the user's, 0 =
/// none) or a default from the window's width, clamped to what fits.
float column_width(float stored, float preferred, float display_width);

/// Writes top-down RGB8 pixels as PNG, atomically.
void write_rgb_png(const std::filesystem::path& path, const std::vector<std::uint8_t>& rgb, int width, int height);

/// RGBA (straight alpha) from the same RGB picture over a black and over a
/// white background: what a transparent screenshot needs without an alpha buffer.
std::vector<std::uint8_t> transparent_from_black_and_white(const std::vector<std::uint8_t>& on_black,
                                                          const std::vector<std::uint8_t>& on_white);

class Viewer {
 public:
  Viewer(const GlApi& gl, AppState& state);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  /// Draws one frame into the bound framebuffer (fb_width x fb_height
  /// pixels; ImGui's io.DisplaySize is the window size in points).
  void frame(int fb_width, int fb_height);

  /// Whether a frame now would show anything new: `input` arrived (or did
  /// within the last few frames, which ImGui needs to settle hover and
  /// focus), the run or a background job moved on, or something animates.
  /// The window waits otherwise: an idle viewer leaves the CPU to the run.
  bool needs_frame(bool input);

  /// Frames drawn so far.
  std::int64_t frames() const { return frames_; }
  /// The iteration of the snapshot on the GPU (-1 before the first upload).
  std::int64_t shown_iteration() const { return shown_iteration_; }
  const MeshRenderer& mesh_renderer() const { return mesh_renderer_; }
  /// The last frame's viewports: the output alone, or input | output (split view).
  const std::vector<Viewport>& viewports() const { return viewports_; }
  /// The aspect the camera was drawn at in viewports()[i].
  float aspect(std::size_t i) const;
  /// What the last click picked (nullopt: nothing, or a click beside the mesh).
  const std::optional<PickResult>& picked() const { return picked_; }
  const FileBrowser& file_browser() const { return browser_; }
  /// Where a panel section's header sat in the last frame that drew it (top
  /// left, window points), by name ("Display", "Export"); (-1, -1) if never.
  ImVec2 section_position(const std::string& name) const;
  /// The centre of the run-written notice's Copy path button in the last frame ((-1, -1): no notice).
  ImVec2 copy_path_button() const { return copy_path_at_; }
  /// What a click does: picks at a window point (ImGui points) in the last frame's viewports.
  void pick_at(ImVec2 point);

 private:
  void sync_gpu();
  /// A side column: its title, side, and where its width and collapsed flag live (settings).
  struct Column {
    const char* title;
    bool right;
    float* width;
    bool* collapsed;
    float preferred;  // the default width on a wide window (points)
  };
  void draw_panels();
  float draw_column(const Column& column, const std::function<void()>& contents);
  float draw_rail(const Column& column);
  void draw_splitter(const Column& column, float width);
  void draw_shortcuts();
  void draw_browser();
  Viewport viewport_rect(int fb_width, int fb_height) const;
  void handle_input(const Viewport& viewport);
  void draw_overlay(const Viewport& viewport);
  void draw_written_notice();
  void layout_viewports(const Viewport& viewport);
  void sync_input_gpu();
  void follow_picked(const Snapshot& snapshot);
  void draw_meshes();
  void draw_pick_panel(const Viewport& viewport);
  void draw_pick_mark();
  void draw_split_labels();
  void write_viewport_png(const Viewport& viewport, float aspect, int fb_width, int fb_height);
  DrawOptions draw_options() const;

  const GlApi& gl_;
  AppState& state_;
  MeshRenderer mesh_renderer_;
  std::unique_ptr<MeshRenderer> input_renderer_;  // split view's left side, made on first use
  ImGuiRenderer imgui_renderer_;
  PromptPanel prompt_panel_;
  MeshPanel mesh_panel_;
  RunPanel run_panel_;
  DisplayPanel display_panel_;
  HyperparametersPanel hyper_panel_;
  PlotsPanel plots_panel_;
  ViewsPanel views_panel_;
  ExportPanel export_panel_;
  LogPanel log_panel_;
  FileBrowser browser_;
  BrowseFor browsing_ = BrowseFor::Nothing;  // the field browser_ fills

  // What the GPU holds, to upload only when it changes.
  std::shared_ptr<const Snapshot> uploaded_;
  MarkerAnchors anchors_;                           // of uploaded_ (empty when the base mesh is shown)
  std::shared_ptr<const Document> uploaded_ghost_;  // held, so a new document never shares its address
  std::shared_ptr<const Snapshot> uploaded_input_;  // what input_renderer_ holds
  HeatQuantity uploaded_input_quantity_ = HeatQuantity::Ratio;
  bool uploaded_input_log_ = false;
  std::vector<Viewport> viewports_;
  std::map<std::string, ImVec2> sections_;  // section headers' positions, for section_position()
  std::optional<PickResult> picked_;
  int fb_height_ = 1;
  ImVec2 copy_path_at_{-1, -1};
  float overlay_bottom_ = 0.0f;  // where the status overlay ends (points): the split labels go below it
  bool uploaded_base_ = false;
  HeatQuantity uploaded_quantity_ = HeatQuantity::Ratio;
  bool uploaded_log_scale_ = true;  // DisplaySettings::log_scale of the upload
  bool heat_log_ = false;           // the uploaded scalars are log10 values
  // What the uploaded markers were built from.
  using MarkerKey = std::tuple<std::int64_t, std::size_t, const Snapshot*, bool, bool, bool, bool, int, bool, int>;
  MarkerKey uploaded_markers_{};
  std::int64_t frames_ = 0, shown_iteration_ = -1;
  // What the last frame showed, for needs_frame().
  static constexpr int kSettleFrames = 3;
  int settle_frames_ = kSettleFrames;
  RunPhase drawn_phase_ = RunPhase::Idle;
  std::size_t drawn_log_version_ = 0;
  std::string drawn_banner_;
  bool drawn_notice_ = false;  // the last frame showed the written notice
  float scale_ = 1.0f;  // framebuffer pixels per ImGui point
  float left_shown_ = 0.0f, right_shown_ = 0.0f;  // what the side columns took this frame (points)
  bool panels_shown_ = true, shortcuts_shown_ = false;
  float heat_min_ = 0.0f, heat_max_ = 1.0f, auto_min_ = 0.0f, auto_max_ = 1.0f;
};

}  // namespace r3m::viewer
