// Every StylizeConfig field as a widget chosen by its JSON type, with the
// range, choices, group and tooltip of config_fields(); edits go to the
// config and the live session at once.
#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <imgui_internal.h>  // TempInputIsActive: is a slider being typed into?
#include <nlohmann/json.hpp>

#include "actions.h"
#include "panels/panels.h"
#include "r3m/core/precision.h"
#include "r3m/stylize/config.h"
#include "r3m/stylize/config_fields.h"

namespace r3m::viewer {

namespace {

using nlohmann::json;

// Draws the widget; returns the new JSON value when it changed this frame.
// Ranges are the ones users explore; ctrl+click on a slider types any valid value.
bool number_widget(const char* label, const ConfigFieldInfo& info, json& value) {
  const std::optional<FieldRange>& range = info.range;
  const ImGuiSliderFlags flags = range && range->logarithmic ? ImGuiSliderFlags_Logarithmic : 0;
  if (value.is_number_float()) {
    double v = value.get<double>();
    const bool changed = range ? ImGui::SliderScalar(label, ImGuiDataType_Double, &v, &range->min, &range->max,
                                                     "%.4g", flags)
                               : ImGui::InputDouble(label, &v, 0, 0, "%.6g");
    if (changed) value = v;
    return changed;
  }
  std::int64_t v = value.get<std::int64_t>();
  bool changed = false;
  if (range) {
    const std::int64_t lo = static_cast<std::int64_t>(range->min), hi = static_cast<std::int64_t>(range->max);
    changed = ImGui::SliderScalar(label, ImGuiDataType_S64, &v, &lo, &hi, "%lld", flags);
  } else {
    changed = ImGui::InputScalar(label, ImGuiDataType_S64, &v);
  }
  if (changed) value = v;
  return changed;
}

// A valid number outside the range users explore: the one kind of edit that asks first.
bool outside_usual_range(const ConfigFieldInfo& info, const json& value) {
  if (!info.range || !value.is_number()) return false;
  const double v = value.get<double>();
  return v < info.range->min || v > info.range->max;
}

bool valid_edit(const StylizeConfig& config, const std::string& field, const std::string& value) {
  StylizeConfig trial = config;
  try {
    set_config_field(trial, field, value);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

}  // namespace

void HyperparametersPanel::apply_or_ask(AppState& state, const ConfigFieldInfo& info, const json& value,
                                        bool record_undo) {
  const std::string text = value.dump();
  if (outside_usual_range(info, value) && valid_edit(state.config, info.name, text)) {
    asking_ = UnusualEdit{info.name, text, *info.range};
    return;
  }
  edit_field(state, info.name, text, record_undo);  // an invalid value is refused with one line
}

void HyperparametersPanel::draw_unusual_popup(AppState& state) {
  constexpr const char* kTitle = "Unusual value";
  if (asking_ && !ImGui::IsPopupOpen(kTitle)) ImGui::OpenPopup(kTitle);
  if (!ImGui::BeginPopupModal(kTitle, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("%s = %s is outside its usual range, %.4g .. %.4g.", asking_->field.c_str(), asking_->value.c_str(),
              asking_->range.min, asking_->range.max);
  ImGui::TextUnformatted("It is valid, but runs are tuned inside that range. Apply it?");
  const bool apply = ImGui::Button("Apply");
  centers_["##apply unusual"] = last_item_center();
  ImGui::SameLine();
  const bool cancel = ImGui::Button("Cancel");
  if (apply) edit_field(state, asking_->field, asking_->value, true);
  if (apply || cancel) {
    asking_.reset();
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void HyperparametersPanel::field(AppState& state, const ConfigFieldInfo& info, const std::string& current,
                                 const std::string& running) {
  const std::string& name = info.name;
  json value = json::parse(current);
  const std::string label = name.substr(name.find('.') == std::string::npos ? 0 : name.find('.') + 1);
  bool changed = false, instant = false, text_entry = false;  // instant widgets record their own undo step
  // The widget follows the table's type; `value` only carries the current value.
  if (info.type == FieldType::Bool) {
    bool v = value.get<bool>();
    changed = instant = ImGui::Checkbox(label.c_str(), &v);
    value = v;
  } else if (info.type == FieldType::Integer || info.type == FieldType::Number) {
    changed = number_widget(label.c_str(), info, value);
    text_entry = !info.range || ImGui::TempInputIsActive(ImGui::GetItemID());
  } else if (info.type == FieldType::Rgb) {
    float rgb[3] = {value[0].get<float>(), value[1].get<float>(), value[2].get<float>()};
    changed = ImGui::ColorEdit3(label.c_str(), rgb, ImGuiColorEditFlags_NoInputs);
    value = json::array({rgb[0], rgb[1], rgb[2]});
  } else if (info.type == FieldType::Choice) {
    std::vector<const char*> names;
    for (const std::string& choice : info.choices) names.push_back(choice.c_str());
    int index = 0;
    for (std::size_t i = 0; i < names.size(); ++i) index = value.get<std::string>() == names[i] ? static_cast<int>(i) : index;
    changed = instant = ImGui::Combo(label.c_str(), &index, names.data(), static_cast<int>(names.size()));
    value = names[static_cast<std::size_t>(index)];
  } else {
    ImGui::Text("%s = %s", label.c_str(), value.dump().c_str());
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s: %s", name.c_str(), info.description.c_str());
  if (ImGui::IsItemActivated()) before_ = current;
  centers_[name] = last_item_center();
  // Typed text applies on Enter or focus loss ("5" on the way to "5e-4"
  // must not reach the run); drags and clicks apply at once.
  if (changed && text_entry) {
    typed_[name] = value.dump();
  } else if (changed) {
    typed_.erase(name);
    apply_or_ask(state, info, value, instant);
  }
  if (const auto typed = typed_.find(name); typed != typed_.end() && !ImGui::IsItemActive()) {
    apply_or_ask(state, info, json::parse(typed->second), false);
    typed_.erase(typed);
  }
  if (!instant && ImGui::IsItemDeactivatedAfterEdit()) state.undo.record({name, before_, field_value(state, name)});
  if (field_needs_restart(name)) restart_note(state, current, running);
}

// A restart-only field: its note, or an action once the edit differs from
// what the live run uses.
void HyperparametersPanel::restart_note(AppState& state, const std::string& current, const std::string& running) {
  ImGui::SameLine();
  if (state.run.has_session() && !running.empty() && running != current) {
    if (ImGui::SmallButton("Restart")) restart_requested_ = true;  // after the panel: Restart ends this run
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("takes effect when a run starts: the live run uses %s. Restart writes it, then starts anew",
                        running.c_str());
    }
    return;
  }
  ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "restart");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("takes effect when a run starts");
}

void HyperparametersPanel::preset_buttons(AppState& state) {
  ImGui::TextUnformatted("Remeshing preset:");
  for (const std::string& name : preset_names()) {
    ImGui::SameLine();
    if (ImGui::SmallButton(name.c_str())) {
      StylizeConfig preset = state.config;
      apply_preset(preset, name);
      const std::map<std::string, std::string> now = field_values(state), wanted = config_values(preset);
      for (const auto& [field, value] : wanted) {
        if (now.at(field) != value) edit_field(state, field, value);
      }
    }
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("%s", name == "paper" ? "sections 3.3-3.4 as written: alpha/beta splits, collapses and flips, "
                                                "E_a as Eq. 15 at w_E = 150"
                                              : "this project's remeshing (the defaults): sizing field, residual, red-green");
    }
  }
}

ImVec2 HyperparametersPanel::widget_center(const std::string& field) const {
  const auto it = centers_.find(field);
  return it == centers_.end() ? ImVec2(-1, -1) : it->second;
}

void HyperparametersPanel::Draw(AppState& state) {
  ImGui::TextDisabled("applied live; Ctrl+Z undoes, Ctrl+Shift+Z redoes");
  preset_buttons(state);
  if (fields_.empty()) {  // the table never changes; the guidance inputs have their own panel
    for (ConfigFieldInfo& f : config_fields()) {
      if (!f.guidance_input) fields_.push_back(std::move(f));
    }
  }
  const std::map<std::string, std::string> values = field_values(state);
  std::map<std::string, std::string> running;  // the live run's values, for the Restart button
  if (state.run.has_session()) {
    running = config_values(state.run.session()->config());
    // A run records auto precision as what it resolved to: "auto" asks for that, not for a restart.
    const std::string resolved = json(precision_name(effective_precision(state.config.precision))).dump();
    if (resolved == running.at("precision")) running["precision"] = values.at("precision");
  }
  for (auto first = fields_.begin(); first != fields_.end();) {
    const auto last = std::find_if(first, fields_.end(), [&](const ConfigFieldInfo& f) { return f.group != first->group; });
    if (ImGui::TreeNodeEx(first->group.c_str(), first == fields_.begin() ? ImGuiTreeNodeFlags_DefaultOpen : 0)) {
      ImGui::PushItemWidth(-170);
      for (auto f = first; f != last; ++f) {
        ImGui::PushID(f->name.c_str());
        field(state, *f, values.at(f->name), running.count(f->name) ? running.at(f->name) : "");
        ImGui::PopID();
      }
      ImGui::PopItemWidth();
      ImGui::TreePop();
    }
    first = last;
  }
  draw_unusual_popup(state);
  if (std::exchange(restart_requested_, false)) start_run(state);
}

}  // namespace r3m::viewer
