// Display, Plots, Views and Log panels: what the run looks like.
#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "actions.h"
#include "panels/panels.h"
#include "r3m/render/views.h"

namespace r3m::viewer {

void draw_colormap_legend(Colormap map, float min, float max, ImVec2 size, bool log) {
  const ColormapTable& table = colormap_table(map);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float step = size.x / static_cast<float>(table.size());
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& c = table[i];
    const ImU32 color = ImGui::ColorConvertFloat4ToU32(ImVec4(c[0], c[1], c[2], 1.0f));
    const float x = origin.x + step * static_cast<float>(i);
    draw->AddRectFilled(ImVec2(x, origin.y), ImVec2(x + step + 0.5f, origin.y + size.y), color);
  }
  ImGui::Dummy(size);
  ImGui::Text("%.3g", min);
  if (log) {
    ImGui::SameLine(std::max(0.0f, 0.5f * (size.x - ImGui::CalcTextSize("log").x)));
    ImGui::TextDisabled("log");
  }
  char right[32];
  std::snprintf(right, sizeof right, "%.3g", max);
  ImGui::SameLine(std::max(0.0f, size.x - ImGui::CalcTextSize(right).x));
  ImGui::TextUnformatted(right);
}

void DisplayPanel::draw_heatmap_settings(DisplaySettings& d) {
  int quantity = static_cast<int>(d.quantity);
  ImGui::Combo("Quantity", &quantity, kHeatQuantityNames, kHeatQuantityCount);
  d.quantity = static_cast<HeatQuantity>(quantity);
  int map = static_cast<int>(d.colormap);
  const char* names[] = {kColormapNames[0].data(), kColormapNames[1].data(), kColormapNames[2].data()};
  ImGui::Combo("Colormap", &map, names, 3);
  d.colormap = static_cast<Colormap>(map);
  ImGui::Checkbox("Auto range", &d.auto_range);
  ImGui::SameLine();
  ImGui::Checkbox("Log scale", &d.log_scale);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("colours by log10 while every value is positive");
  if (!d.auto_range) ImGui::DragFloatRange2("Range", &d.range_min, &d.range_max, 0.01f);
  draw_colormap_legend(d.colormap, shown_min, shown_max, ImVec2(ImGui::GetContentRegionAvail().x, 12), shown_log);
}

void DisplayPanel::draw_marker_settings(AppState& state) {
  DisplaySettings& d = state.display;
  ImGui::SameLine();
  ImGui::Checkbox("split", &d.show_splits);
  ImGui::SameLine();
  ImGui::Checkbox("collapse", &d.show_collapses);
  ImGui::SameLine();
  ImGui::Checkbox("flip", &d.show_flips);
  ImGui::SliderInt("Passes shown", &d.fade_passes, 1, 10);
  ImGui::SliderFloat("Marker size", &d.marker_size, 2.0f, 20.0f);
  std::size_t splits = 0, collapses = 0, flips = 0;
  if (!state.markers.passes.empty()) {
    const RemeshReport& last = state.markers.passes.back().second;
    splits = last.splits.size();
    collapses = last.collapses.size();
    flips = last.flips.size();
  }
  ImGui::TextColored(ImVec4(0.2f, 0.9f, 0.3f, 1), "%zu splits", splits);
  ImGui::SameLine();
  ImGui::TextColored(ImVec4(0.95f, 0.25f, 0.2f, 1), "%zu collapses", collapses);
  ImGui::SameLine();
  ImGui::TextColored(ImVec4(0.9f, 0.35f, 0.95f, 1), "%zu flips", flips);
  ImGui::SliderInt("Most markers", &d.max_markers, 500, 50000, "%d", ImGuiSliderFlags_Logarithmic);
  if (shown_markers < total_markers) {  // the row stays when nothing is thinned: no jump when a pass arrives
    ImGui::TextDisabled("showing %zu of %zu markers, spread over the mesh", shown_markers, total_markers);
  } else {
    ImGui::TextDisabled("showing all %zu markers", total_markers);
  }
}

void DisplayPanel::Draw(AppState& state) {
  DisplaySettings& d = state.display;
  int surface = static_cast<int>(d.surface);
  ImGui::RadioButton("Colors", &surface, static_cast<int>(Surface::Colors));
  ImGui::SameLine();
  ImGui::RadioButton("Grey", &surface, static_cast<int>(Surface::Grey));
  ImGui::SameLine();
  ImGui::RadioButton("Heatmap", &surface, static_cast<int>(Surface::Heatmap));
  d.surface = static_cast<Surface>(surface);
  ImGui::Checkbox("Base mesh", &d.base_mesh);
  ImGui::SameLine();
  ImGui::Checkbox("Wireframe", &d.wireframe);
  ImGui::SameLine();
  ImGui::Checkbox("Ghost input", &d.ghost);
  ImGui::Checkbox("Split view: input | output (S)", &d.split);
  if (d.surface == Surface::Heatmap) draw_heatmap_settings(d);
  ImGui::Checkbox("Markers", &d.markers);
  if (d.markers) draw_marker_settings(state);
  if (ImGui::Button("Frame (F)")) frame_mesh(state);
  ImGui::SameLine();
  if (ImGui::Button("Optimizer view (0)")) optimizer_view(state);
  ImGui::TextDisabled("drag: orbit  right/shift-drag: pan  wheel: zoom  1/3/7: front/side/top");
}

namespace {

// IterationLog::seconds, in pipeline order ("backward" is the sum of the
// four backward stages and is left out; "score" only on scored iterations).
constexpr const char* kStages[] = {"nsf",           "render",          "guidance",     "density", "guidance_backward",
                                   "render_backward", "nsf_backward", "adam",         "remesh",  "score"};

double iteration_seconds(const IterationLog& log) {
  double total = 0;
  for (const char* stage : kStages) {
    const auto it = log.seconds.find(stage);
    total += it == log.seconds.end() ? 0.0 : it->second;
  }
  return total;
}

// Where the last iteration's time went, one bar per stage.
void stage_bars(const IterationLog& log) {
  const double total = iteration_seconds(log);
  if (total <= 0) return;
  for (const char* stage : kStages) {
    const auto it = log.seconds.find(stage);
    if (it == log.seconds.end()) continue;
    char text[64];
    std::snprintf(text, sizeof text, "%s %.0f ms", stage, 1e3 * it->second);
    ImGui::ProgressBar(static_cast<float>(it->second / total), ImVec2(-1, 0), text);
  }
}

std::vector<float> series(const IterationHistory& history, const std::string& term) {
  std::vector<float> values;
  values.reserve(history.size());
  for (const IterationLog& log : history) {
    if (term.empty()) {
      values.push_back(static_cast<float>(log.loss));
    } else if (term == "vertices") {
      values.push_back(static_cast<float>(log.vertices));
    } else if (term == "seconds") {
      values.push_back(static_cast<float>(iteration_seconds(log)));
    } else {
      const auto it = log.terms.find(term);
      values.push_back(it == log.terms.end() ? 0.0f : static_cast<float>(it->second));
    }
  }
  return values;
}

// The scored iterations' MES only (a scored run scores every render_every).
std::vector<float> score_series(const IterationHistory& history) {
  std::vector<float> values;
  for (const IterationLog& log : history) {
    if (std::isfinite(log.score)) values.push_back(static_cast<float>(log.score));
  }
  return values;
}

// Where a live change took effect: x positions of the iterations after it.
struct PlotMarks {
  std::vector<int64_t> guidance, fields;  // after_iteration of each event
};

PlotMarks marks_of(const std::vector<RunEvent>& events) {
  PlotMarks marks;
  for (const RunEvent& e : events) (e.field == "guidance" ? marks.guidance : marks.fields).push_back(e.after_iteration);
  return marks;
}

// Where a plot's parts lie on the screen, for the lines drawn over it.
struct PlotFrame {
  float left = 0, right = 0, top = 0, bottom = 0;
  // Iteration i (1-based) is at index i - 1; a change after it acts from i + 1.
  float x_after(int64_t after_iteration, std::size_t count) const {
    return left + static_cast<float>(after_iteration) / static_cast<float>(count - 1) * (right - left);
  }
};

// The plot just drawn at `size`: ImGui spans the values over the frame less
// its padding (the label, if any, lies to the right of the frame).
PlotFrame frame_of_last_plot(ImVec2 size) {
  const ImVec2 lo = ImGui::GetItemRectMin();
  const ImVec2 pad = ImGui::GetStyle().FramePadding;
  return {lo.x + pad.x, lo.x + size.x - pad.x, lo.y + pad.y, lo.y + size.y - pad.y};
}

void draw_marks(const PlotFrame& f, std::size_t count, const PlotMarks& marks) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  auto line_at = [&](int64_t after_iteration, ImU32 color) {
    const float x = f.x_after(after_iteration, count);
    if (x < f.left || x > f.right) return;
    draw->AddLine(ImVec2(x, f.top), ImVec2(x, f.bottom), color, 1.5f);
  };
  for (int64_t i : marks.fields) line_at(i, IM_COL32(200, 200, 200, 140));
  for (int64_t i : marks.guidance) line_at(i, IM_COL32(255, 150, 40, 220));
}

// A series over iterations 1..n: ImGui's own line plot (hovering shows the
// iteration and value), its range in the corner, and a vertical line where
// the guidance (orange) or a field (grey) changed. A `ceiling` above zero
// (the vertex budget) is drawn as a dashed line, and the scale runs from
// zero to it, so the plot shows how much of it the run has spent.
void plot(const char* label, const std::vector<float>& values, const PlotMarks* marks = nullptr, float ceiling = 0.0f) {
  const ImVec2 size(ImGui::GetContentRegionAvail().x, 48);
  if (values.empty()) {  // an empty frame of the same size: the first iteration moves nothing below
    const float none = 0.0f;
    const std::string overlay = std::string(label) + ": no iterations yet";
    ImGui::PlotLines(label, &none, 0, 0, overlay.c_str(), 0.0f, 1.0f, size);
    return;
  }
  const auto [min_it, max_it] = std::minmax_element(values.begin(), values.end());
  const float scale_max = ceiling > 0 ? 1.08f * std::max(ceiling, *max_it) : FLT_MAX;
  char overlay[64];
  std::snprintf(overlay, sizeof overlay, "%s %.4g", label, values.back());
  ImGui::PlotLines(label, values.data(), static_cast<int>(values.size()), 0, overlay, ceiling > 0 ? 0.0f : FLT_MAX,
                   scale_max, size);
  const PlotFrame f = frame_of_last_plot(size);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  char range[64];
  std::snprintf(range, sizeof range, "%.3g..%.3g", *min_it, *max_it);
  draw->AddText(ImVec2(f.left, f.bottom - ImGui::GetTextLineHeight() + 2), IM_COL32(160, 160, 160, 200), range);
  if (ceiling > 0) {
    const float y = f.bottom - ceiling / scale_max * (f.bottom - f.top);
    for (float x = f.left; x < f.right; x += 8.0f)
      draw->AddLine(ImVec2(x, y), ImVec2(std::min(x + 4.0f, f.right), y), IM_COL32(120, 200, 255, 200), 1.0f);
    char budget[48];
    std::snprintf(budget, sizeof budget, "budget %.0f", ceiling);
    const float w = ImGui::CalcTextSize(budget).x;
    draw->AddText(ImVec2(f.right - w, y + 1), IM_COL32(120, 200, 255, 230), budget);
  }
  if (marks && values.size() >= 2) draw_marks(f, values.size(), *marks);
}

// The run's remesh passes: how many, the latest, and the most operations one had.
struct PassSummary {
  std::size_t passes = 0, most = 1;
  const IterationLog* last = nullptr;
};

PassSummary summarize_passes(const IterationHistory& history) {
  PassSummary summary;
  for (const IterationLog& log : history) {
    if (!log.remesh.pass) continue;
    summary.most = std::max({summary.most, log.remesh.splits, log.remesh.collapses + log.remesh.flips});
    ++summary.passes;
    summary.last = &log;
  }
  return summary;
}

// Each remesh pass's operations at its iteration, on the same x axis as the
// plots above: splits up (green), collapses and flips down (red, purple), so
// a run shows whether its remeshing goes on after the first pass. Hovering
// names the nearest pass.
void pass_operations_plot(const IterationHistory& history) {
  const ImVec2 size(ImGui::GetContentRegionAvail().x, 48);
  ImGui::InvisibleButton("##pass_operations", size);
  const ImVec2 origin = ImGui::GetItemRectMin();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), ImGui::GetColorU32(ImGuiCol_FrameBg),
                      ImGui::GetStyle().FrameRounding);
  const PlotFrame f = frame_of_last_plot(size);
  const PassSummary summary = summarize_passes(history);
  char overlay[96] = "remesh: no pass yet";
  if (summary.last) {
    std::snprintf(overlay, sizeof overlay, "remesh +%zu -%zu, %zu passes", summary.last->remesh.splits,
                  summary.last->remesh.collapses + summary.last->remesh.flips, summary.passes);
  }
  const float text_width = ImGui::CalcTextSize(overlay).x;  // centred on top, as PlotLines puts its overlay
  draw->AddText(ImVec2(0.5f * (f.left + f.right - text_width), f.top - 2), ImGui::GetColorU32(ImGuiCol_Text), overlay);
  const float mid = 0.5f * (f.top + f.bottom), half = 0.5f * (f.bottom - f.top);
  draw->AddLine(ImVec2(f.left, mid), ImVec2(f.right, mid), IM_COL32(120, 120, 120, 160));
  if (history.size() < 2) return;
  const IterationLog* hovered = nullptr;
  float hovered_distance = 6.0f;  // pixels
  for (const IterationLog& log : history) {
    if (!log.remesh.pass) continue;
    const float x = f.x_after(log.iteration - 1, history.size());
    // On a square-root scale: a late pass moves a few dozen vertices where the first ones split hundreds.
    const auto height = [&](std::size_t n) {
      return n ? std::max(1.0f, half * std::sqrt(static_cast<float>(n) / static_cast<float>(summary.most))) : 0.0f;
    };
    const float up = height(log.remesh.splits), down = height(log.remesh.collapses), flip = height(log.remesh.flips);
    draw->AddLine(ImVec2(x, mid), ImVec2(x, mid - up), IM_COL32(60, 220, 90, 255), 2.0f);
    draw->AddLine(ImVec2(x, mid), ImVec2(x, mid + down), IM_COL32(240, 70, 60, 255), 2.0f);
    draw->AddLine(ImVec2(x + 2, mid), ImVec2(x + 2, mid + flip), IM_COL32(230, 90, 240, 255), 2.0f);
    const float distance = std::abs(ImGui::GetIO().MousePos.x - x);
    if (distance < hovered_distance) {
      hovered_distance = distance;
      hovered = &log;
    }
  }
  if (hovered && ImGui::IsItemHovered()) {
    ImGui::SetTooltip("pass at iteration %lld: %zu splits, %zu collapses, %zu flips",
                      static_cast<long long>(hovered->iteration), hovered->remesh.splits, hovered->remesh.collapses,
                      hovered->remesh.flips);
  }
}

}  // namespace

void PlotsPanel::Draw(AppState& state) {
  // The same rows before, during and after a run (empty frames without
  // iterations), so Start and Restart move nothing in the column.
  const auto snap = state.current_snapshot();
  const IterationHistory none;
  const IterationHistory& h = snap ? snap->history : none;
  const PlotMarks marks = marks_of(state.run.has_session() ? state.run.session()->events() : std::vector<RunEvent>{});
  plot("loss", series(h, ""), &marks);
  for (const RenderSetKind kind : kRenderSetKinds)
    plot(render_set_name(kind), series(h, render_set_name(kind)), &marks);
  plot("E_a", series(h, "density"), &marks);
  const bool budgeted = snap && state.config.remesh;  // a run that never remeshes has no budget to show
  plot("vertices", series(h, "vertices"), &marks, budgeted ? static_cast<float>(snap->vertex_budget) : 0.0f);
  pass_operations_plot(h);
  plot("seconds", series(h, "seconds"), &marks);
  if (!state.config.score_model.empty()) plot("MES", score_series(h));  // a run with a score_model
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextDisabled("lines: guidance (orange), field (grey); remesh: splits up, collapses down");
  ImGui::PopTextWrapPos();
  if (h.empty()) ImGui::BeginDisabled();
  const bool stages = ImGui::TreeNode("Time per stage (last iteration)");  // CLIP, rasterizer, NSF apart
  if (h.empty()) ImGui::EndDisabled();
  if (stages) {
    if (!h.empty()) stage_bars(h.back());
    ImGui::TreePop();
  }
}

ViewsPanel::~ViewsPanel() {
  for (ImTextureID t : textures_) renderer_.delete_texture(t);
}

void ViewsPanel::refresh(std::shared_ptr<const Snapshot> snapshot) {
  // [B,3,H,W] float in [0,1] -> one RGB8 texture per view.
  const at::Tensor views = (snapshot->views.clamp(0, 1) * 255).round().to(at::kByte).permute({0, 2, 3, 1}).contiguous();
  const int count = static_cast<int>(views.size(0));
  size_ = static_cast<int>(views.size(1));
  const int width = static_cast<int>(views.size(2));
  for (int i = count; i < static_cast<int>(textures_.size()); ++i) renderer_.delete_texture(textures_[i]);
  textures_.resize(count, nullptr);
  for (int i = 0; i < count; ++i) {
    textures_[i] = renderer_.upload_rgb_texture(textures_[i], width, size_, views[i].data_ptr<std::uint8_t>());
  }
  shown_ = std::move(snapshot);
}

void ViewsPanel::Draw(AppState& state) {
  const auto snap = state.run.snapshot();
  if (!snap || !snap->views.defined() || snap->views.dim() != 4) {
    ImGui::TextDisabled("the optimizer's renders appear here");
    return;
  }
  if (shown_ != snap) refresh(snap);
  const float edge = 88.0f;
  const float avail = ImGui::GetContentRegionAvail().x;
  float x = 0;
  for (std::size_t i = 0; i < textures_.size(); ++i) {
    if (i > 0 && x + edge <= avail) ImGui::SameLine();
    if (i > 0 && x + edge > avail) x = 0;
    ImGui::Image(textures_[i], ImVec2(edge, edge));
    x += edge + ImGui::GetStyle().ItemSpacing.x;
  }
}

void LogPanel::Draw(AppState& state) {
  if (ImGui::SmallButton("Clear")) state.log.clear();
  ImGui::SameLine();
  ImGui::Checkbox("info", &show_info_);
  ImGui::SameLine();
  ImGui::TextDisabled("drag the bar below to resize");
  // A splitter: the log keeps the height the user gives it.
  ImGui::InvisibleButton("##logsize", ImVec2(-1, 6));
  // From where the drag began, not per-frame deltas: a pointer that jumps
  // (xdotool, remote desktops) moves and releases within one frame.
  if (ImGui::IsItemActivated()) drag_start_height_ = height_;
  if (ImGui::IsItemActive() || ImGui::IsItemDeactivated()) {
    height_ = std::clamp(drag_start_height_ - ImGui::GetMouseDragDelta(0, 0.0f).y, 60.0f, 2000.0f);
  }
  if (ImGui::IsItemHovered() || ImGui::IsItemActive()) ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeNS);
  bar_center_ = last_item_center();
  ImGui::GetWindowDrawList()->AddRectFilled(ImGui::GetItemRectMin(), ImGui::GetItemRectMax(),
                                            ImGui::GetColorU32(ImGuiCol_Separator));
  ImGui::BeginChild("##log", ImVec2(0, height_), true);
  ImGui::PushTextWrapPos(0.0f);  // wrapped at the panel's edge: a run folder's path is read whole
  for (const LogLine& line : state.log.lines()) {
    if (line.level == LogLevel::Info && !show_info_) continue;
    const ImVec4 color = line.level == LogLevel::Error     ? ImVec4(1.0f, 0.4f, 0.35f, 1)
                         : line.level == LogLevel::Warning ? ImVec4(1.0f, 0.8f, 0.3f, 1)
                                                           : ImGui::GetStyleColorVec4(ImGuiCol_Text);
    ImGui::TextColored(color, "%s", line.text.c_str());
  }
  ImGui::PopTextWrapPos();
  const std::size_t version = state.log.version();
  if (version != seen_version_) ImGui::SetScrollHereY(1.0f);  // follow new lines
  seen_version_ = version;
  ImGui::EndChild();
}

}  // namespace r3m::viewer
