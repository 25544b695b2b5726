#include "viewer.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>

#include "actions.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/render/image_io.h"

namespace r3m::viewer {

namespace {

// The GLFW backend indexes io.KeysDown by GLFW key codes (letters are ASCII).
constexpr int kKeyEscape = 256, kKeyTab = 258, kKeyF1 = 290, kKeySpace = ' ', kKeyLeftBracket = '[',
              kKeyRightBracket = ']';
constexpr float kClickSlop = 3.0f;  // points a press may move and still be a click (a pick), not a drag
constexpr int kSplitGap = 2;        // framebuffer pixels between the split view's halves

constexpr const char* kShortcuts[][2] = {
    {"drag", "orbit"},
    {"click", "pick the face and vertex under the cursor (Esc clears)"},
    {"right drag, Shift+drag", "pan"},
    {"wheel", "zoom"},
    {"double-click", "recenter on the mesh"},
    {"Space", "Start, Pause or Resume the run"},
    {"F", "frame the mesh"},
    {"0", "the optimizer's camera"},
    {"1 / 3 / 7", "front / side / top"},
    {"S", "split view: input | output, one camera"},
    {"Ctrl+O", "open a mesh: the file browser (arrows, Enter, Backspace up)"},
    {"Ctrl+Z, Ctrl+Shift+Z or Ctrl+Y", "undo, redo an edit"},
    {"Ctrl+Q", "quit (the run folder is written first, as on closing the window)"},
    {"Ctrl+Enter in the prompt", "apply the prompt"},
    {"Ctrl+click a slider", "type a value (applied on Enter)"},
    {"Tab", "hide or show the side panels"},
    {"[ / ]", "collapse or expand the left / right panel (drag an inner edge to resize)"},
    {"F1", "this list"},
};

std::vector<float> floats_of(const at::Tensor& t) {
  const at::Tensor c = t.to(at::kFloat).contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}

std::vector<std::uint32_t> indices_of(const at::Tensor& faces) {
  const at::Tensor c = faces.to(at::kInt).contiguous();
  const std::int32_t* p = c.data_ptr<std::int32_t>();
  return {p, p + c.numel()};
}

MeshGeometry geometry_of(const Snapshot& snap, bool base) {
  MeshGeometry g;
  g.positions = floats_of(base ? snap.base_vertices : snap.vertices);
  if (snap.colors.defined()) g.colors = floats_of(snap.colors);
  g.faces = indices_of(snap.faces);
  return g;
}

MeshGeometry geometry_of(const Mesh& mesh) {
  const MeshTensors t = to_tensors(mesh);
  return {floats_of(t.vertices), {}, indices_of(t.faces)};
}

glm::vec3 to_glm(const Vec3& v) { return {v[0], v[1], v[2]}; }

}  // namespace

std::vector<float> heat_values(const Snapshot& snapshot, HeatQuantity quantity) {
  const at::Tensor& t = quantity == HeatQuantity::MeanLength       ? snapshot.mean_length
                        : quantity == HeatQuantity::Complexity     ? snapshot.complexity
                        : quantity == HeatQuantity::TargetLength   ? snapshot.target_length
                        : quantity == HeatQuantity::RelativeLength ? snapshot.relative_length
                                                                   : snapshot.ratio;
  return t.defined() ? floats_of(t) : std::vector<float>{};
}

bool take_log10(std::vector<float>& values) {
  if (values.empty() || std::any_of(values.begin(), values.end(), [](float v) { return v <= 0.0f; })) return false;
  for (float& v : values) v = std::log10(v);
  return true;
}

std::pair<float, float> robust_range(const std::vector<float>& values) {
  std::vector<float> finite;
  finite.reserve(values.size());
  for (float v : values) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  if (finite.empty()) return {0.0f, 1.0f};
  auto at_fraction = [&finite](double f) {
    auto it = finite.begin() + static_cast<std::ptrdiff_t>(f * static_cast<double>(finite.size() - 1));
    std::nth_element(finite.begin(), it, finite.end());
    return *it;
  };
  const float lo = at_fraction(0.02), hi = at_fraction(0.98);
  return hi > lo ? std::pair{lo, hi} : std::pair{lo, lo + 1e-6f};
}

MarkerAnchors marker_anchors(const Snapshot& snapshot) {
  MarkerAnchors anchors;
  if (!snapshot.ids.defined() || !snapshot.vertices.defined()) return anchors;
  const std::vector<float> p = floats_of(snapshot.vertices);
  const at::Tensor ids = snapshot.ids.contiguous();
  const std::int64_t* id = ids.data_ptr<std::int64_t>();
  anchors.reserve(static_cast<std::size_t>(ids.numel()));
  for (std::int64_t i = 0; i < ids.numel(); ++i)
    anchors.emplace(id[i], glm::vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
  return anchors;
}

std::vector<Marker> build_markers(const MarkerHistory& history, const DisplaySettings& d,
                                  const MarkerAnchors& anchors) {
  auto where = [&anchors](VertexId id, const Vec3& fallback) {
    const auto it = anchors.find(id);
    return it != anchors.end() ? it->second : to_glm(fallback);
  };
  std::vector<Marker> markers;
  const std::size_t n = history.passes.size();
  for (std::size_t i = 0; i < n; ++i) {
    // The newest pass is opaque; each older one fades by an equal step.
    const float alpha = 1.0f - static_cast<float>(n - 1 - i) / static_cast<float>(std::max(d.fade_passes, 1));
    if (alpha <= 0.0f) continue;
    const RemeshReport& r = history.passes[i].second;
    if (d.show_splits) {
      for (const auto& s : r.splits) markers.push_back({where(s.id, s.position), {0.2f, 0.9f, 0.3f, alpha}});
    }
    if (d.show_collapses) {
      for (const auto& c : r.collapses) markers.push_back({where(c.survivor, c.position), {0.95f, 0.25f, 0.2f, alpha}});
    }
    if (d.show_flips) {
      for (const auto& f : r.flips) {
        const glm::vec3 a = where(f.new_edge[0], f.new_positions[0]), b = where(f.new_edge[1], f.new_positions[1]);
        markers.push_back({0.5f * (a + b), {0.9f, 0.35f, 0.95f, alpha}});
      }
    }
  }
  return markers;
}

std::vector<Marker> thin_markers(std::vector<Marker> markers, std::size_t max_markers) {
  if (markers.size() <= max_markers) return markers;
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const Marker& m : markers) {
    lo = glm::min(lo, m.position);
    hi = glm::max(hi, m.position);
  }
  const glm::vec3 extent = glm::max(hi - lo, glm::vec3(1e-9f));
  for (int resolution = 256;; resolution /= 2) {
    std::unordered_map<std::uint64_t, std::size_t> cell_of;  // cell -> the newest marker in it
    for (std::size_t i = markers.size(); i-- > 0;) {
      const glm::vec3 c = glm::min((markers[i].position - lo) / extent * static_cast<float>(resolution),
                                   glm::vec3(static_cast<float>(resolution - 1)));
      const std::uint64_t key = (static_cast<std::uint64_t>(c.x) << 42) | (static_cast<std::uint64_t>(c.y) << 21) |
                                static_cast<std::uint64_t>(c.z);
      cell_of.emplace(key, i);
    }
    if (cell_of.size() > max_markers && resolution > 1) continue;
    std::vector<bool> keep(markers.size(), false);
    for (const auto& [cell, i] : cell_of) keep[i] = true;
    std::vector<Marker> kept;
    kept.reserve(cell_of.size());
    for (std::size_t i = 0; i < markers.size(); ++i) {
      if (keep[i]) kept.push_back(markers[i]);  // in the input's order: older passes drawn first
    }
    return kept;
  }
}

namespace {

// Rows of `channels` bytes per pixel, top row first, as an 8-bit PNG.
void write_png_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& pixels, int width,
                     int height, int channels) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  at::Tensor bytes = at::empty({height, width, channels}, at::kByte);
  std::memcpy(bytes.data_ptr<std::uint8_t>(), pixels.data(), pixels.size());
  write_png(path, bytes.permute({2, 0, 1}).to(at::kFloat).div(255.0));
}

}  // namespace

void write_rgb_png(const std::filesystem::path& path, const std::vector<std::uint8_t>& rgb, int width, int height) {
  write_png_bytes(path, rgb, width, height, 3);
}

std::vector<std::uint8_t> transparent_from_black_and_white(const std::vector<std::uint8_t>& on_black,
                                                          const std::vector<std::uint8_t>& on_white) {
  // Over black a pixel is a * c, over white a * c + (1 - a): a = 1 - (white - black).
  std::vector<std::uint8_t> rgba(on_black.size() / 3 * 4);
  for (std::size_t p = 0; p < on_black.size() / 3; ++p) {
    int spread = 0;
    for (int k = 0; k < 3; ++k) spread += on_white[3 * p + k] - on_black[3 * p + k];
    const double alpha = std::clamp(1.0 - spread / (3.0 * 255.0), 0.0, 1.0);
    for (int k = 0; k < 3; ++k) {
      rgba[4 * p + k] = alpha > 0 ? static_cast<std::uint8_t>(std::min(255.0, on_black[3 * p + k] / alpha + 0.5)) : 0;
    }
    rgba[4 * p + 3] = static_cast<std::uint8_t>(alpha * 255.0 + 0.5);
  }
  return rgba;
}

Viewer::Viewer(const GlApi& gl, AppState& state)
    : gl_(gl), state_(state), mesh_renderer_(gl), imgui_renderer_(gl), views_panel_(imgui_renderer_) {}

Viewer::~Viewer() = default;

void Viewer::sync_gpu() {
  const auto snap = state_.current_snapshot();
  const DisplaySettings& d = state_.display;
  if (snap != uploaded_) {
    if (snap) update_markers(state_, *snap);
    shown_iteration_ = snap ? snap->iteration : -1;
  }
  if (snap != uploaded_ || d.base_mesh != uploaded_base_ || d.quantity != uploaded_quantity_ ||
      d.log_scale != uploaded_log_scale_) {
    mesh_renderer_.upload_mesh(snap ? geometry_of(*snap, d.base_mesh) : MeshGeometry{});
    std::vector<float> heat = snap ? heat_values(*snap, d.quantity) : std::vector<float>{};
    heat_log_ = d.log_scale && take_log10(heat);
    uploaded_log_scale_ = d.log_scale;
    mesh_renderer_.upload_scalar(heat);
    std::tie(auto_min_, auto_max_) = robust_range(heat);
    anchors_ = snap && !d.base_mesh ? marker_anchors(*snap) : MarkerAnchors{};
    if (snap) follow_picked(*snap);
    uploaded_ = snap;
    uploaded_base_ = d.base_mesh;
    uploaded_quantity_ = d.quantity;
  }
  if (state_.document != uploaded_ghost_) {
    mesh_renderer_.upload_ghost(state_.document ? geometry_of(state_.document->normalized) : MeshGeometry{});
    uploaded_ghost_ = state_.document;
    picked_.reset();  // its rows belong to the previous mesh
  }
  if (d.split) sync_input_gpu();
  // Markers change with a new pass, a new snapshot (anchors) or a toggle.
  const MarkerKey key{state_.markers.passes.empty() ? -1 : state_.markers.passes.back().first,
                      state_.markers.passes.size(),
                      uploaded_.get(),
                      d.markers,
                      d.show_splits,
                      d.show_collapses,
                      d.show_flips,
                      d.fade_passes,
                      d.base_mesh,
                      d.max_markers};
  if (key != uploaded_markers_) {
    std::vector<Marker> markers = d.markers ? build_markers(state_.markers, d, anchors_) : std::vector<Marker>{};
    display_panel_.total_markers = markers.size();
    markers = thin_markers(std::move(markers), static_cast<std::size_t>(std::max(d.max_markers, 1)));
    display_panel_.shown_markers = markers.size();
    mesh_renderer_.upload_markers(markers);
    uploaded_markers_ = key;
  }
  // heat_min_/max_ are on the uploaded scale; the manual range and the legends are values.
  const auto to_scale = [this](float v) { return heat_log_ ? std::log10(std::max(v, 1e-30f)) : v; };
  const auto to_value = [this](float s) { return heat_log_ ? std::pow(10.0f, s) : s; };
  heat_min_ = d.auto_range ? auto_min_ : to_scale(d.range_min);
  heat_max_ = d.auto_range ? auto_max_ : std::max(to_scale(d.range_max), heat_min_ + 1e-6f);
  display_panel_.shown_min = to_value(heat_min_);
  display_panel_.shown_max = to_value(heat_max_);
  display_panel_.shown_log = heat_log_;
}

void Viewer::sync_input_gpu() {
  const auto input = state_.document ? state_.document->preview : nullptr;
  if (input == uploaded_input_ && state_.display.quantity == uploaded_input_quantity_ &&
      heat_log_ == uploaded_input_log_) {
    return;
  }
  if (!input_renderer_) input_renderer_ = std::make_unique<MeshRenderer>(gl_);
  input_renderer_->upload_mesh(input ? geometry_of(*input, false) : MeshGeometry{});
  std::vector<float> heat = input ? heat_values(*input, state_.display.quantity) : std::vector<float>{};
  // The output's scale, so one colour means one value on both sides.
  if (heat_log_) {
    for (float& v : heat) v = std::log10(std::max(v, 1e-30f));
  }
  input_renderer_->upload_scalar(heat);
  uploaded_input_ = input;
  uploaded_input_quantity_ = state_.display.quantity;
  uploaded_input_log_ = heat_log_;
}

// A pick on the output follows its vertex into each new snapshot by stable id.
void Viewer::follow_picked(const Snapshot& snapshot) {
  if (!picked_ || picked_->input) return;
  if (follow_pick(snapshot, state_.display.base_mesh, *picked_)) return;
  state_.log.info("the picked vertex (id " + std::to_string(picked_->vertex_id) + ") is gone at iteration " +
                  std::to_string(snapshot.iteration) + ": remeshing removed it");
  picked_.reset();
}

namespace {

// Where the browser starts: the field's file if set, else the open mesh's folder.
std::filesystem::path browse_start(const AppState& state, BrowseFor what) {
  const std::string& field = what == BrowseFor::Target ? state.prompt.target
                             : what == BrowseFor::Image ? state.prompt.image
                                                        : state.mesh_path_input;
  if (!field.empty()) return field;
  return state.document ? std::filesystem::path(state.document->path) : std::filesystem::current_path();
}

FileBrowserOptions browse_options(BrowseFor what) {
  if (what == BrowseFor::Image) return {"Image prompt", {".png", ".jpg", ".jpeg"}};
  return {what == BrowseFor::Target ? "Target mesh" : "Open mesh", {".obj", ".ply", ".off", ".stl"}};
}

}  // namespace

void Viewer::draw_browser() {
  if (state_.pending_browse != BrowseFor::Nothing) {
    browsing_ = std::exchange(state_.pending_browse, BrowseFor::Nothing);
    browser_.open(browse_start(state_, browsing_), browse_options(browsing_));
  }
  const std::optional<std::string> chosen = browser_.Draw();
  if (!chosen) return;
  if (browsing_ == BrowseFor::Mesh) {
    state_.mesh_path_input = *chosen;
    state_.pending_open = *chosen;  // next frame, as a dropped file
  } else {
    (browsing_ == BrowseFor::Target ? state_.prompt.target : state_.prompt.image) = *chosen;
  }
}

namespace {

constexpr float kRailWidth = 24.0f;  // a collapsed column's strip, its expand button (points)
constexpr float kMinColumn = 220.0f, kSplitterWidth = 6.0f;

// A fixed window: the layout places it, the user's click does not raise it
// over the splitters.
constexpr ImGuiWindowFlags kColumnFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                          ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                                          ImGuiWindowFlags_NoBringToFrontOnFocus;

}  // namespace

// The width a column is drawn at: the user's (dragged) one, else 30 % of the
// window up to its preferred width (1280 points: 340 + 370, a 570-point
// viewport; 1024: 307 + 307, a 410-point one), never under kMinColumn or over 45 %.
float column_width(float stored, float preferred, float display_width) {
  const float widest = std::max(kMinColumn, 0.45f * display_width);
  const float width = stored > 0 ? stored : std::clamp(0.3f * display_width, kMinColumn, preferred);
  return std::floor(std::clamp(width, kMinColumn, widest));  // whole points: the viewport's edge is the window's
}

float Viewer::draw_rail(const Column& c) {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(c.right ? io.DisplaySize.x - kRailWidth : 0, 0));
  ImGui::SetNextWindowSize(ImVec2(kRailWidth, io.DisplaySize.y));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(2, 6));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowMinSize, ImVec2(1, 1));
  ImGui::Begin(c.right ? "##rail-right" : "##rail-left", nullptr, kColumnFlags | ImGuiWindowFlags_NoDecoration);
  ImGui::PopStyleVar(2);
  if (ImGui::Button(c.right ? "<" : ">", ImVec2(-1, 0))) *c.collapsed = false;
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Show the %s panel (%s)", c.title, c.right ? "]" : "[");
  ImGui::End();
  return kRailWidth;
}

// Dragging the column's inner edge sets its width (kept in settings.json).
void Viewer::draw_splitter(const Column& c, float width) {
  const ImGuiIO& io = ImGui::GetIO();
  const float edge = c.right ? io.DisplaySize.x - width : width;
  ImGui::SetNextWindowPos(ImVec2(edge - 0.5f * kSplitterWidth, 0));
  ImGui::SetNextWindowSize(ImVec2(kSplitterWidth, io.DisplaySize.y));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowMinSize, ImVec2(1, 1));
  ImGui::Begin(c.right ? "##splitter-right" : "##splitter-left", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoBackground);
  ImGui::PopStyleVar(2);
  ImGui::InvisibleButton("##edge", ImVec2(kSplitterWidth, io.DisplaySize.y));
  if (ImGui::IsItemActive() && io.MouseDelta.x != 0.0f) {
    *c.width = column_width(width + (c.right ? -io.MouseDelta.x : io.MouseDelta.x), c.preferred, io.DisplaySize.x);
  }
  if (ImGui::IsItemHovered() || ImGui::IsItemActive()) {
    ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeEW);
    const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
    ImGui::GetWindowDrawList()->AddRectFilled(ImVec2(lo.x + 2, lo.y), ImVec2(hi.x - 2, hi.y),
                                              ImGui::GetColorU32(ImGuiCol_SeparatorActive));
  }
  ImGui::End();
}

// A full-height column at a side of the window, or its rail when collapsed;
// returns the width it takes from the viewport (points).
float Viewer::draw_column(const Column& c, const std::function<void()>& contents) {
  if (*c.collapsed) return draw_rail(c);
  const ImGuiIO& io = ImGui::GetIO();
  const float width = column_width(*c.width, c.preferred, io.DisplaySize.x);
  ImGui::SetNextWindowPos(ImVec2(c.right ? io.DisplaySize.x - width : 0, 0));
  ImGui::SetNextWindowSize(ImVec2(width, io.DisplaySize.y));
  if (ImGui::Begin(c.title, nullptr, kColumnFlags)) {
    if (ImGui::SmallButton(c.right ? "Hide >" : "< Hide")) *c.collapsed = true;
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Collapse this panel to a strip (%s); Tab hides both", c.right ? "]" : "[");
    contents();
  }
  ImGui::End();
  draw_splitter(c, width);
  return width;
}

void Viewer::draw_panels() {
  draw_shortcuts();
  left_shown_ = right_shown_ = 0.0f;
  if (!panels_shown_) return;
  const auto section = [this](const char* name, bool open) {
    const bool shown = ImGui::CollapsingHeader(name, open ? ImGuiTreeNodeFlags_DefaultOpen : 0);
    sections_[name] = ImGui::GetItemRectMin();
    return shown;
  };
  AppSettings& s = state_.settings;
  left_shown_ = draw_column({"TextR3Mesh", false, &s.left_panel_width, &s.left_panel_collapsed, 340.0f}, [&] {
    if (section("Prompt", true)) prompt_panel_.Draw(state_);
    if (section("Mesh", true)) mesh_panel_.Draw(state_);
    if (section("Run", true)) run_panel_.Draw(state_);
    if (section("Display", true)) display_panel_.Draw(state_);
  });
  // Views last: its thumbnails arrive with the first full-set render and push nothing down.
  right_shown_ = draw_column({"Inspect", true, &s.right_panel_width, &s.right_panel_collapsed, 370.0f}, [&] {
    if (section("Plots", true)) plots_panel_.Draw(state_);
    if (section("Hyperparameters", false)) hyper_panel_.Draw(state_);
    if (section("Export", true)) export_panel_.Draw(state_);
    if (section("Log", true)) log_panel_.Draw(state_);
    if (section("Views", true)) views_panel_.Draw(state_);
  });
}

ImVec2 Viewer::section_position(const std::string& name) const {
  const auto it = sections_.find(name);
  return it == sections_.end() ? ImVec2(-1, -1) : it->second;
}

void Viewer::draw_shortcuts() {
  if (!shortcuts_shown_) return;
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(0.5f * io.DisplaySize.x, 0.5f * io.DisplaySize.y), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (ImGui::Begin("Shortcuts (F1)", &shortcuts_shown_, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings)) {
    if (ImGui::BeginTable("##keys", 2)) {
      for (const auto& [keys, what] : kShortcuts) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(keys);
        ImGui::TableNextColumn();
        ImGui::TextDisabled("%s", what);
      }
      ImGui::EndTable();
    }
  }
  ImGui::End();
}

Viewport Viewer::viewport_rect(int fb_width, int fb_height) const {
  const int left = static_cast<int>(left_shown_ * scale_), right = static_cast<int>(right_shown_ * scale_);
  if (fb_width - left - right < 64) return {0, 0, fb_width, fb_height};  // too narrow: under the panels
  return {left, 0, fb_width - left - right, fb_height};
}

void Viewer::handle_input(const Viewport& vp) {
  ImGuiIO& io = ImGui::GetIO();
  if (!io.WantCaptureKeyboard) {
    const bool ctrl = io.KeyCtrl;
    if (ctrl && ImGui::IsKeyPressed('Z')) io.KeyShift ? redo(state_) : undo(state_);
    if (ctrl && ImGui::IsKeyPressed('Y')) redo(state_);
    if (ctrl && ImGui::IsKeyPressed('O')) state_.pending_browse = BrowseFor::Mesh;
    if (ctrl && ImGui::IsKeyPressed('Q')) state_.quit_requested = true;
    if (!ctrl && ImGui::IsKeyPressed('F')) frame_mesh(state_);
    if (!ctrl && ImGui::IsKeyPressed('0')) optimizer_view(state_);
    const float azim = static_cast<float>(state_.config.center_azim_deg);
    if (!ctrl && ImGui::IsKeyPressed('1')) state_.camera.look_from(azim, 0);
    if (!ctrl && ImGui::IsKeyPressed('3')) state_.camera.look_from(azim + 90, 0);
    if (!ctrl && ImGui::IsKeyPressed('7')) state_.camera.look_from(azim, 89);
    if (!ctrl && ImGui::IsKeyPressed(kKeyTab)) panels_shown_ = !panels_shown_;
    AppSettings& s = state_.settings;
    if (!ctrl && ImGui::IsKeyPressed(kKeyLeftBracket)) s.left_panel_collapsed = !s.left_panel_collapsed;
    if (!ctrl && ImGui::IsKeyPressed(kKeyRightBracket)) s.right_panel_collapsed = !s.right_panel_collapsed;
    if (!ctrl && ImGui::IsKeyPressed('S')) state_.display.split = !state_.display.split;
    if (!ctrl && ImGui::IsKeyPressed(kKeySpace, false)) toggle_run(state_);
    if (ImGui::IsKeyPressed(kKeyEscape)) picked_.reset();
    if (ImGui::IsKeyPressed(kKeyF1)) shortcuts_shown_ = !shortcuts_shown_;
  }
  if (io.WantCaptureMouse) return;
  // A click (released where it was pressed) picks, as in Polyscope; a drag orbits.
  if (ImGui::IsMouseReleased(0) && io.MouseDragMaxDistanceSqr[0] <= kClickSlop * kClickSlop) pick_at(io.MousePos);
  const float scale = scale_;
  // The press's own frame moves nothing: a pointer that jumps and presses at
  // once (xdotool, remote desktops, tablets) brings the whole jump as its delta.
  const auto held = [](int button) { return ImGui::IsMouseDown(button) && !ImGui::IsMouseClicked(button); };
  const bool pan = held(1) || (held(0) && io.KeyShift);
  if (pan) {
    state_.camera.pan(io.MouseDelta.x, io.MouseDelta.y, static_cast<float>(vp.height) / std::max(scale, 1e-3f));
  } else if (held(0)) {
    state_.camera.orbit(io.MouseDelta.x, io.MouseDelta.y);
  }
  if (io.MouseWheel != 0.0f) state_.camera.zoom(io.MouseWheel);
  if (ImGui::IsMouseDoubleClicked(0)) {  // recenter on the mesh, keeping the zoom
    const float distance = state_.camera.distance;
    frame_mesh(state_);
    state_.camera.distance = distance;
  }
}

// Where the last write of the run folder went (also in the Log): the full path and two actions.
void Viewer::draw_written_notice() {
  const std::string folder = state_.last_written->folder.string();
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.55f, 0.9f, 0.55f, 1.0f));
  ImGui::TextWrapped("run written to %s (iteration %lld)", folder.c_str(),
                     static_cast<long long>(state_.last_written->iteration));
  ImGui::PopStyleColor();
  if (ImGui::SmallButton("Open folder") && !open_folder(folder))
    state_.log.warning("xdg-open did not start: " + folder);
  ImGui::SameLine();
  if (ImGui::SmallButton("Copy path")) ImGui::SetClipboardText(folder.c_str());
  copy_path_at_ = last_item_center();
}

void Viewer::draw_overlay(const Viewport& vp) {
  const ImGuiIO& io = ImGui::GetIO();
  const float scale = scale_;
  const float x = static_cast<float>(vp.x) / scale + 8, width = static_cast<float>(vp.width) / scale - 16;
  ImGui::SetNextWindowPos(ImVec2(x, 8), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(width, 0), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.55f);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoFocusOnAppearing;
  ImGui::Begin("##status", nullptr, flags);
  const auto snap = state_.current_snapshot();
  // Frames are drawn on demand, so a frame rate means something only while the run moves.
  char fps[32] = "";
  if (state_.run.phase() == RunPhase::Running) std::snprintf(fps, sizeof fps, "  |  %.0f fps", io.Framerate);
  // Wrapped: a narrow viewport (1024 px, both columns) shows the whole line.
  ImGui::TextWrapped("%s  |  iteration %lld  |  %zu vertices%s", phase_name(state_.run.phase()),
              static_cast<long long>(snap ? snap->iteration : 0), mesh_renderer_.vertex_count(), fps);
  if (state_.run.phase() == RunPhase::Starting) ImGui::TextUnformatted("loading CLIP and building the style field...");
  if (state_.closing) ImGui::TextUnformatted("closing: finishing the iteration, then writing the run's outputs...");
  drawn_notice_ = written_notice_shown(state_);
  copy_path_at_ = ImVec2(-1, -1);
  if (drawn_notice_) draw_written_notice();
  if (!state_.banner_error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::TextWrapped("%s", state_.banner_error.c_str());
    ImGui::PopStyleColor();
    if (ImGui::SmallButton("Dismiss")) state_.banner_error.clear();
  }
  if (clip_missing(state_)) {
    if (state_.download.active()) {
      const float p = state_.download.progress();
      ImGui::ProgressBar(p < 0 ? 0.0f : p, ImVec2(-1, 0), state_.download.status().c_str());
    } else {
      ImGui::TextWrapped(
          "No CLIP weights found: text and image prompts need ViT-B/32 (338 MB). "
          "Target-mesh guidance and everything else work without them.");
      if (ImGui::Button("Download ViT-B/32")) state_.download.start("ViT-B/32");
    }
  }
  if (state_.display.surface == Surface::Heatmap) {
    ImGui::TextUnformatted(kHeatQuantityNames[static_cast<int>(state_.display.quantity)]);
    draw_colormap_legend(state_.display.colormap, display_panel_.shown_min, display_panel_.shown_max,
                         ImVec2(std::min(width - 16, 320.0f), 10), heat_log_);
  }
  overlay_bottom_ = ImGui::GetWindowPos().y + ImGui::GetWindowHeight();
  ImGui::End();
}

DrawOptions Viewer::draw_options() const {
  const DisplaySettings& d = state_.display;
  DrawOptions o;
  o.surface = d.surface;
  o.wireframe = d.wireframe;
  o.ghost = d.ghost;
  o.markers = d.markers;
  o.colormap = d.colormap;
  o.heat_min = heat_min_;
  o.heat_max = heat_max_;
  o.marker_size = d.marker_size;
  o.cull_closed = d.cull_closed;
  return o;
}

bool Viewer::needs_frame(bool input) {
  if (input) settle_frames_ = kSettleFrames;
  if (settle_frames_ > 0) return true;
  const bool pending = !state_.pending_open.empty() || !state_.pending_screenshot.empty() ||
                       !state_.pending_viewport_png.empty() || state_.closing ||
                       state_.quit_requested;
  const bool moved = state_.run.job_ready() || state_.run.phase() != drawn_phase_ ||
                     state_.current_snapshot() != uploaded_ || state_.log.version() != drawn_log_version_ ||
                     state_.banner_error != drawn_banner_ || written_notice_shown(state_) != drawn_notice_;
  if (pending || moved) settle_frames_ = kSettleFrames;
  // A turntable's progress bar moves while it renders.
  return pending || moved || state_.download.active() || state_.turntable.active() || autosave_due(state_);
}

void Viewer::frame(int fb_width, int fb_height) {
  if (const std::string error = state_.run.poll(); !error.empty()) state_.banner_error = error;
  poll_turntable(state_);
  std::string download_error;
  if (state_.download.finished(&download_error)) {
    download_error.empty() ? state_.log.info("CLIP ViT-B/32 downloaded") : report_error(state_, download_error);
  }
  if (!state_.pending_open.empty()) open_mesh(state_, std::exchange(state_.pending_open, {}));
  autosave(state_);
  sync_gpu();
  const ImGuiIO& io = ImGui::GetIO();
  scale_ = io.DisplaySize.x > 0 ? static_cast<float>(fb_width) / io.DisplaySize.x : 1.0f;  // HiDPI

  ImGui::NewFrame();
  draw_panels();
  draw_browser();
  const Viewport vp = viewport_rect(fb_width, fb_height);
  fb_height_ = fb_height;
  layout_viewports(vp);
  state_.view_aspect = aspect(viewports_.size() - 1);  // F frames the mesh in what one side shows
  handle_input(vp);
  draw_overlay(vp);
  draw_pick_panel(vp);
  draw_pick_mark();
  draw_split_labels();
  ImGui::Render();

  if (!state_.pending_viewport_png.empty()) {
    write_viewport_png(viewports_.back(), aspect(viewports_.size() - 1), fb_width, fb_height);
  }
  gl_.Viewport(0, 0, fb_width, fb_height);
  const ImVec4 bg = ImGui::GetStyleColorVec4(ImGuiCol_WindowBg);
  gl_.ClearColor(bg.x, bg.y, bg.z, 1.0f);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  draw_meshes();
  imgui_renderer_.render(ImGui::GetDrawData());
  settle_frames_ = std::max(settle_frames_ - 1, 0);
  drawn_phase_ = state_.run.phase();
  drawn_log_version_ = state_.log.version();
  drawn_banner_ = state_.banner_error;
  if (!state_.pending_screenshot.empty()) {
    const auto path = std::exchange(state_.pending_screenshot, {});
    try {
      write_rgb_png(path, read_pixels_rgb(gl_, fb_width, fb_height), fb_width, fb_height);
      state_.log.info("screenshot " + path.string());
    } catch (const std::exception& e) {
      report_error(state_, e.what());
    }
  }
  ++frames_;
}

float Viewer::aspect(std::size_t i) const {
  if (i >= viewports_.size()) return 1.0f;
  return static_cast<float>(viewports_[i].width) / static_cast<float>(std::max(viewports_[i].height, 1));
}

// The split view halves the viewport: equal widths, so one camera draws both
// sides alike and a point sits at the same place in each.
void Viewer::layout_viewports(const Viewport& vp) {
  const int half = (vp.width - kSplitGap) / 2;
  if (!state_.display.split || !state_.document || half < 32) {
    viewports_ = {vp};
    if (picked_ && picked_->input) picked_.reset();  // its side is gone
    return;
  }
  viewports_ = {{vp.x, vp.y, half, vp.height}, {vp.x + vp.width - half, vp.y, half, vp.height}};
}

void Viewer::draw_meshes() {
  const std::size_t out = viewports_.size() - 1;
  mesh_renderer_.draw_cached(state_.camera.view_projection(aspect(out)), viewports_[out], draw_options());
  if (viewports_.size() < 2 || !input_renderer_) return;
  DrawOptions input = draw_options();
  input.markers = input.ghost = false;  // no passes on the input, and it is the ghost
  input_renderer_->draw_cached(state_.camera.view_projection(aspect(0)), viewports_[0], input);
}

void Viewer::pick_at(ImVec2 point) {
  const glm::vec2 pixel(point.x * scale_, point.y * scale_);
  for (std::size_t i = 0; i < viewports_.size(); ++i) {
    const auto ndc = viewport_ndc(viewports_[i], fb_height_, pixel);
    if (!ndc) continue;
    const bool input = viewports_.size() > 1 && i == 0;
    const auto snap = input ? state_.document->preview : state_.current_snapshot();
    const Ray ray = camera_ray(state_.camera, aspect(i), *ndc);
    picked_ = snap ? pick(*snap, !input && state_.display.base_mesh, ray) : std::nullopt;
    if (picked_) picked_->input = input;
    return;
  }
}

namespace {

void text_vec3(const char* label, const glm::vec3& v) { ImGui::Text("%s (%.4f, %.4f, %.4f)", label, v.x, v.y, v.z); }

}  // namespace

// The picked face and vertex, bottom left of the viewport; the values follow
// the vertex through new snapshots (its stable id), the face is the clicked one.
void Viewer::draw_pick_panel(const Viewport& vp) {
  if (!picked_) return;
  const PickResult& p = *picked_;
  const float x = static_cast<float>(vp.x) / scale_ + 8, bottom = static_cast<float>(fb_height_ - vp.y) / scale_ - 8;
  ImGui::SetNextWindowPos(ImVec2(x, bottom), ImGuiCond_Always, ImVec2(0, 1));
  ImGui::SetNextWindowBgAlpha(0.75f);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoFocusOnAppearing;
  ImGui::Begin("##pick", nullptr, flags);
  ImGui::Text("Picked%s (Esc clears)", p.input ? " on the input" : viewports_.size() > 1 ? " on the output" : "");
  ImGui::Text("face %lld at iteration %lld: vertices %lld %lld %lld", static_cast<long long>(p.face),
              static_cast<long long>(p.iteration), static_cast<long long>(p.corners[0]),
              static_cast<long long>(p.corners[1]), static_cast<long long>(p.corners[2]));
  ImGui::Text("vertex %lld (id %lld), values at iteration %lld", static_cast<long long>(p.vertex),
              static_cast<long long>(p.vertex_id), static_cast<long long>(p.shown_iteration));
  text_vec3("position, unit box", p.position);
  if (state_.document) {
    const Vec3 in = state_.document->transform.invert(Vec3(p.position.x, p.position.y, p.position.z));
    text_vec3("position, input", to_glm(in));
  }
  const bool heatmap = state_.display.surface == Surface::Heatmap;
  for (int q = 0; q < kHeatQuantityCount; ++q) {
    const bool shown = heatmap && q == static_cast<int>(state_.display.quantity);  // the one the colors show
    const ImVec4 color = shown ? ImVec4(1.0f, 0.85f, 0.3f, 1.0f) : ImGui::GetStyleColorVec4(ImGuiCol_Text);
    if (std::isnan(p.heat[q])) {
      ImGui::TextColored(color, "%s: -", kHeatQuantityNames[q]);
    } else {
      ImGui::TextColored(color, "%s: %.5g", kHeatQuantityNames[q], p.heat[q]);
    }
  }
  if (p.color.x >= 0) ImGui::Text("color (%.3f, %.3f, %.3f)", p.color.x, p.color.y, p.color.z);
  ImGui::End();
}

// A ring on the picked vertex and the clicked face's outline (while the
// snapshot it was picked on is shown), over the mesh and under the panels.
void Viewer::draw_pick_mark() {
  if (!picked_) return;
  ImDrawList* draw = ImGui::GetBackgroundDrawList();
  const ImU32 color = IM_COL32(255, 220, 40, 255);
  for (std::size_t i = 0; i < viewports_.size(); ++i) {
    if ((viewports_.size() > 1 && i == 0) != picked_->input) continue;
    const glm::mat4 vp = state_.camera.view_projection(aspect(i));
    auto to_points = [&](glm::vec3 world) -> std::optional<ImVec2> {
      const auto pixel = window_pixel(vp, viewports_[i], fb_height_, world);
      if (!pixel || !viewport_ndc(viewports_[i], fb_height_, *pixel)) return std::nullopt;
      return ImVec2(pixel->x / scale_, pixel->y / scale_);
    };
    if (picked_->shown_iteration == picked_->iteration) {
      const auto a = to_points(picked_->corner_positions[0]), b = to_points(picked_->corner_positions[1]),
                 c = to_points(picked_->corner_positions[2]);
      if (a && b && c) draw->AddTriangle(*a, *b, *c, color, 1.5f);
    }
    if (const auto at = to_points(picked_->position)) {
      draw->AddCircle(*at, 7.0f, color, 0, 2.0f);
      draw->AddCircleFilled(*at, 2.5f, color);
    }
  }
}

void Viewer::draw_split_labels() {
  if (viewports_.size() < 2) return;
  ImDrawList* draw = ImGui::GetBackgroundDrawList();
  const auto snap = state_.current_snapshot();
  const std::string output = "output, iteration " + std::to_string(snap ? snap->iteration : 0);
  const char* labels[2] = {"input", output.c_str()};
  for (int i = 0; i < 2; ++i) {  // under the status overlay, clear of the pick panel at the bottom
    const Viewport& v = viewports_[static_cast<std::size_t>(i)];
    draw->AddText(ImVec2(static_cast<float>(v.x) / scale_ + 10, overlay_bottom_ + 6), IM_COL32(230, 230, 230, 220),
                  labels[i]);
  }
}

// The mesh alone (no panels, no overlay) drawn over black and over white,
// so the background's alpha follows without an alpha channel in the window.
void Viewer::write_viewport_png(const Viewport& vp, float aspect, int fb_width, int fb_height) {
  const auto path = std::exchange(state_.pending_viewport_png, {});
  std::vector<std::uint8_t> shots[2];
  for (int white = 0; white < 2; ++white) {
    DrawOptions options = draw_options();
    options.background = glm::vec3(static_cast<float>(white));  // the renderer clears the viewport to it
    mesh_renderer_.draw(state_.camera.view_projection(aspect), vp, options);
    const std::vector<std::uint8_t> frame = read_pixels_rgb(gl_, fb_width, fb_height);
    // GL's viewport origin is the bottom left; the frame is read top row first.
    const int top = fb_height - vp.y - vp.height;
    for (int y = 0; y < vp.height; ++y) {
      const auto row = frame.begin() + (static_cast<std::ptrdiff_t>(top + y) * fb_width + vp.x) * 3;
      shots[white].insert(shots[white].end(), row, row + static_cast<std::ptrdiff_t>(vp.width) * 3);
    }
  }
  try {
    write_png_bytes(path, transparent_from_black_and_white(shots[0], shots[1]), vp.width, vp.height, 4);
    state_.log.info("viewport " + path.string() + " (transparent background)");
  } catch (const std::exception& e) {
    report_error(state_, e.what());
  }
}

}  // namespace r3m::viewer
