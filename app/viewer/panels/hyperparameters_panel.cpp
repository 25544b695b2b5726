// Every StylizeConfig field as a widget chosen by its JSON type, with a
// sensible range; edits go to the config and the live session at once.
#include <cstdint>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "actions.h"
#include "panels/panels.h"

namespace r3m::viewer {

namespace {

using nlohmann::json;

struct Range {
  double min, max;
  bool logarithmic = false;
};

// Ranges a user explores; ctrl+click on a slider types any valid value.
const std::map<std::string, Range>& ranges() {
  static const std::map<std::string, Range> table{
      {"image_weight", {0, 10}},
      {"target_weight", {0, 10}},
      {"iterations", {1, 10000, true}},
      {"learning_rate", {1e-5, 1e-1, true}},
      {"lr_decay", {0.5, 1}},
      {"lr_decay_every", {1, 1000, true}},
      {"normal_r", {0, 1}},
      {"n_views", {1, 16}},
      {"view_std", {0.5, 10}},
      {"center_azim_deg", {-180, 180}},
      {"center_elev_deg", {-89, 89}},
      {"radius", {0.5, 5}},
      {"local_min_radius", {0.1, 5}},
      {"render_size", {32, 512}},
      {"weight_full", {0, 10}},
      {"weight_local", {0, 10}},
      {"weight_displ", {0, 10}},
      {"density_weight", {0, 100}},
      {"remesh_every", {1, 100}},
      {"prior_every", {1, 100}},
      {"nsf.sigma", {0.5, 50, true}},
      {"nsf.fourier_features", {16, 1024, true}},
      {"nsf.width", {16, 1024, true}},
      {"nsf.base_layers", {1, 10}},
      {"nsf.head_layers", {1, 10}},
      {"nsf.max_displacement", {0.005, 0.5, true}},
      {"remesh_options.budget_factor", {1, 16}},
      {"remesh_options.growth_per_pass", {0.05, 2}},
      {"remesh_options.split_length_factor", {1.05, 3}},
      {"remesh_options.collapse_short_factor", {0.1, 0.95}},
      {"remesh_options.max_collapse_fraction", {0, 0.2}},
      {"remesh_options.curvature_floor", {0.01, 10, true}},
      {"remesh_options.sizing_exponent", {0, 2, false}},
      {"remesh_options.sizing_sweeps", {0, 10}},
      {"remesh_options.min_target_length", {1e-4, 0.05, true}},
      {"remesh_options.min_angle_degrees", {0, 45}},
      {"remesh_options.alpha", {0.05, 0.95}},
      {"remesh_options.beta", {0.05, 10, true}},
      {"remesh_options.smoothing_sweeps", {0, 10}},
      {"remesh_options.kappa_min", {0.05, 1}},
      {"remesh_options.kappa_max", {1, 8}},
      {"remesh_options.collapse_length_factor", {1, 3}},
      {"remesh_options.max_vertices", {1000, 1000000, true}},
      {"remesh_options.min_edge_length", {1e-4, 0.05, true}},
      {"remesh_options.max_normal_change_degrees", {10, 90}},
      {"remesh_options.max_flip_dihedral_degrees", {0, 90}},
      {"render_every", {0, 1000}},
      {"checkpoint_every", {0, 1000}},
      {"threads", {0, 64}},
  };
  return table;
}

// The names an enum field takes, as its JSON spells them.
const std::map<std::string, std::vector<const char*>>& enum_choices() {
  static const std::map<std::string, std::vector<const char*>> table{
      {"remesh_options.collapse_rule", {"flat", "literal"}},
      {"remesh_options.sizing_rule", {"target_length", "paper"}},
  };
  return table;
}

bool edited_in_other_panels(const std::string& name) {
  return name == "prompts" || name == "image_prompt" || name == "target_mesh" || name == "model" || name == "vocab";
}

const char* group_of(const std::string& name) {
  if (name.rfind("nsf.", 0) == 0) return "Neural style field";
  if (name.rfind("remesh", 0) == 0 || name == "prior_every" || name == "density_weight") return "Remeshing";
  return "Optimization";
}

// Draws the widget; returns the new JSON value when it changed this frame.
bool number_widget(const char* label, const std::string& name, json& value) {
  const auto it = ranges().find(name);
  const ImGuiSliderFlags flags = it != ranges().end() && it->second.logarithmic ? ImGuiSliderFlags_Logarithmic : 0;
  if (value.is_number_float()) {
    double v = value.get<double>();
    const bool changed = it != ranges().end() ? ImGui::SliderScalar(label, ImGuiDataType_Double, &v, &it->second.min,
                                                                    &it->second.max, "%.4g", flags)
                                              : ImGui::InputDouble(label, &v, 0, 0, "%.6g");
    if (changed) value = v;
    return changed;
  }
  std::int64_t v = value.get<std::int64_t>();
  bool changed = false;
  if (it != ranges().end()) {
    const std::int64_t lo = static_cast<std::int64_t>(it->second.min), hi = static_cast<std::int64_t>(it->second.max);
    changed = ImGui::SliderScalar(label, ImGuiDataType_S64, &v, &lo, &hi, "%lld", flags);
  } else {
    changed = ImGui::InputScalar(label, ImGuiDataType_S64, &v);
  }
  if (changed) value = v;
  return changed;
}

}  // namespace

void HyperparametersPanel::field(AppState& state, const std::string& name, const std::string& current) {
  json value = json::parse(current);
  const std::string label = name.substr(name.find('.') == std::string::npos ? 0 : name.find('.') + 1);
  bool changed = false, instant = false;  // instant widgets record their own undo step
  if (value.is_boolean()) {
    bool v = value.get<bool>();
    changed = instant = ImGui::Checkbox(label.c_str(), &v);
    value = v;
  } else if (value.is_number()) {
    changed = number_widget(label.c_str(), name, value);
  } else if (value.is_array() && value.size() == 3) {
    float rgb[3] = {value[0].get<float>(), value[1].get<float>(), value[2].get<float>()};
    changed = ImGui::ColorEdit3(label.c_str(), rgb, ImGuiColorEditFlags_NoInputs);
    value = json::array({rgb[0], rgb[1], rgb[2]});
  } else if (const auto choices = enum_choices().find(name); value.is_string() && choices != enum_choices().end()) {
    const std::vector<const char*>& names = choices->second;
    int index = 0;
    for (std::size_t i = 0; i < names.size(); ++i) index = value.get<std::string>() == names[i] ? static_cast<int>(i) : index;
    changed = instant = ImGui::Combo(label.c_str(), &index, names.data(), static_cast<int>(names.size()));
    value = names[static_cast<std::size_t>(index)];
  } else {
    ImGui::Text("%s = %s", label.c_str(), value.dump().c_str());
  }
  if (ImGui::IsItemActivated()) before_ = current;
  if (changed) edit_field(state, name, value.dump(), instant);
  if (!instant && ImGui::IsItemDeactivatedAfterEdit()) state.undo.record({name, before_, field_value(state, name)});
  if (field_needs_restart(name)) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "restart");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("takes effect when a run starts");
  }
}

void HyperparametersPanel::Draw(AppState& state) {
  ImGui::TextDisabled("applied live; Ctrl+Z undoes, Ctrl+Shift+Z redoes");
  // The field list never changes: grouped once.
  static const std::map<std::string, std::vector<std::string>> groups = [] {
    std::map<std::string, std::vector<std::string>> g;
    for (const std::string& name : config_field_names()) {
      if (!edited_in_other_panels(name)) g[group_of(name)].push_back(name);
    }
    return g;
  }();
  const std::map<std::string, std::string> values = field_values(state);
  for (const char* group : {"Optimization", "Neural style field", "Remeshing"}) {
    if (!ImGui::TreeNodeEx(group, group[0] == 'O' ? ImGuiTreeNodeFlags_DefaultOpen : 0)) continue;
    ImGui::PushItemWidth(-170);
    for (const std::string& name : groups.at(group)) {
      ImGui::PushID(name.c_str());
      field(state, name, values.at(name));
      ImGui::PopID();
    }
    ImGui::PopItemWidth();
    ImGui::TreePop();
  }
}

}  // namespace r3m::viewer
