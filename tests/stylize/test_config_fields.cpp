// The config field table (config_fields()): one entry per JSON field, with
// the group, description, default, range and choices the CLI and the viewer show.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "r3m/core/errors.h"
#include "r3m/stylize/config.h"
#include "r3m/stylize/config_fields.h"

namespace r3m {
namespace {

using nlohmann::json;

json at_path(const json& j, const std::string& dotted) {
  std::string path = "/" + dotted;
  std::replace(path.begin(), path.end(), '.', '/');
  return j.at(json::json_pointer(path));
}

TEST(ConfigFields, OneEntryPerJsonFieldInTheSameOrder) {
  std::vector<std::string> names;
  for (const ConfigFieldInfo& f : config_fields()) names.push_back(f.name);
  EXPECT_EQ(names, config_field_names());
}

TEST(ConfigFields, DefaultsAreTheStructDefaults) {
  const json defaults = json::parse(config_to_json(StylizeConfig{}));
  for (const ConfigFieldInfo& f : config_fields()) {
    EXPECT_EQ(json::parse(f.default_json), at_path(defaults, f.name)) << f.name;
  }
}

TEST(ConfigFields, EveryFieldHasAGroupAOneLineDescriptionAndAType) {
  const std::vector<std::string> groups = config_field_groups();
  EXPECT_EQ(groups, (std::vector<std::string>{"Guidance", "Optimization", "Views", "Loss weights", "Remeshing",
                                              "Neural style field", "Outputs"}));
  std::string previous;
  std::set<std::string> closed;
  for (const ConfigFieldInfo& f : config_fields()) {
    EXPECT_FALSE(f.description.empty()) << f.name;
    EXPECT_EQ(f.description.find('\n'), std::string::npos) << f.name;
    EXPECT_LE(f.description.size(), 80u) << f.name << ": one line in --help-all";
    if (f.group != previous) {
      EXPECT_FALSE(closed.count(f.group)) << f.group << " is split: " << f.name << " comes after another group";
      closed.insert(previous);
      previous = f.group;
    }
    const json value = json::parse(f.default_json);
    switch (f.type) {
      case FieldType::Bool: EXPECT_TRUE(value.is_boolean()) << f.name; break;
      case FieldType::Integer: EXPECT_TRUE(value.is_number_integer()) << f.name; break;
      case FieldType::Number: EXPECT_TRUE(value.is_number()) << f.name; break;
      case FieldType::Choice:
        ASSERT_TRUE(value.is_string()) << f.name;
        EXPECT_NE(std::find(f.choices.begin(), f.choices.end(), value.get<std::string>()), f.choices.end()) << f.name;
        break;
      case FieldType::Rgb: EXPECT_EQ(value.size(), 3u) << f.name; break;
      case FieldType::Text: EXPECT_TRUE(value.is_string()) << f.name; break;
      case FieldType::Prompts: EXPECT_TRUE(value.is_array()) << f.name; break;
    }
    EXPECT_EQ(f.type == FieldType::Choice, !f.choices.empty()) << f.name;
  }
}

TEST(ConfigFields, RangesHoldTheDefaultAndAreValid) {
  int with_range = 0;
  for (const ConfigFieldInfo& f : config_fields()) {
    if (!f.range) continue;
    ++with_range;
    ASSERT_TRUE(f.type == FieldType::Integer || f.type == FieldType::Number) << f.name;
    EXPECT_LT(f.range->min, f.range->max) << f.name;
    if (f.range->logarithmic) {
      EXPECT_GT(f.range->min, 0) << f.name << ": a log slider needs min > 0";
    }
    const double v = json::parse(f.default_json).get<double>();
    EXPECT_GE(v, f.range->min) << f.name;
    EXPECT_LE(v, f.range->max) << f.name;
    // Both ends are values a user may set: the viewer's slider reaches them.
    for (const double end : {f.range->min, f.range->max}) {
      StylizeConfig c;
      const std::string text = f.type == FieldType::Integer ? std::to_string(static_cast<long long>(end))
                                                            : json(end).dump();
      // Bounded by another field (radius, collapse_rule) that has its own widget.
      if ((f.name == "local_min_radius" && end > c.radius) || (f.name == "radius" && end < c.local_min_radius) ||
          f.name == "remesh_options.beta")
        continue;
      EXPECT_NO_THROW(set_config_field(c, f.name, text)) << f.name << " = " << text;
    }
  }
  EXPECT_GE(with_range, 40);
}

// Values of `f` other than its default, in the order to try them (a range's
// ends first: another field may bound one of them).
std::vector<std::string> other_values(const ConfigFieldInfo& f) {
  const json d = json::parse(f.default_json);
  std::vector<std::string> out;
  auto number = [&](double v) {
    out.push_back(f.type == FieldType::Integer ? std::to_string(static_cast<long long>(v)) : json(v).dump());
  };
  switch (f.type) {
    case FieldType::Bool: out.push_back(d.get<bool>() ? "false" : "true"); break;
    case FieldType::Integer:
    case FieldType::Number:
      if (f.range) {
        number(f.range->min);
        number(f.range->max);
        number(0.5 * (f.range->min + f.range->max));
      }
      number(d.get<double>() + 1);
      if (f.type == FieldType::Integer && !f.range) number(1024);  // texture takes powers of two only
      break;
    case FieldType::Choice:
      for (const std::string& c : f.choices) out.push_back(json(c).dump());
      break;
    case FieldType::Text: out.push_back(R"("custom.value")"); break;
    case FieldType::Rgb: out.push_back("[0.25, 0.5, 0.75]"); break;
    case FieldType::Prompts: out.push_back(R"([{"text": "a vase", "weight": 0.5}])"); break;
  }
  return out;
}

// Issue 13: each field of the table, set alone to a value other than its
// default, changes its own JSON path and no other, and survives the JSON
// round trip: every entry is a distinct member that the struct's reader,
// writer and setter all know (a table entry without its member, or two
// entries on one member, fails here).
TEST(ConfigFields, EachFieldSetToAnotherValueChangesOnlyItselfAndRoundTrips) {
  for (const ConfigFieldInfo& f : config_fields()) {
    StylizeConfig base;
    if (f.name == "remesh_options.collapse_rule") base.remesh_options.beta = 0.25f;  // literal needs beta <= alpha
    const json defaults = json::parse(config_to_json(base)).flatten();
    std::string path = "/" + f.name;
    std::replace(path.begin(), path.end(), '.', '/');
    bool changed = false;
    for (const std::string& value : other_values(f)) {
      StylizeConfig c = base;
      try {
        set_config_field(c, f.name, value);
      } catch (const ConfigError&) {
        continue;  // out of bounds given the other fields' defaults: try the next value
      }
      const std::string text = config_to_json(c);
      const json flat = json::parse(text).flatten();
      if (flat == defaults) continue;  // the value was the default after all
      changed = true;
      for (const auto& [key, v] : flat.items()) {
        if (key.rfind(path, 0) == 0) continue;
        EXPECT_EQ(v, defaults.value(key, json())) << f.name << " = " << value << " also changed " << key;
      }
      EXPECT_EQ(config_to_json(config_from_json(text)), text) << f.name << " = " << value;
      break;
    }
    EXPECT_TRUE(changed) << f.name << ": no value other than the default could be set";
  }
}

TEST(ConfigFields, GuidanceInputsAreTheFiveWithTheirOwnOptions) {
  std::set<std::string> inputs;
  for (const ConfigFieldInfo& f : config_fields()) {
    if (f.guidance_input) inputs.insert(f.name);
  }
  EXPECT_EQ(inputs, (std::set<std::string>{"prompts", "image_prompt", "target_mesh", "model", "vocab"}));
}

// The hard bounds are validate()'s: a value just past a bound is refused
// with the table's rule, the bound itself passes where it is closed, and
// every slider range and default lies inside them.
TEST(ConfigFields, HardBoundsAreWhatValidateRefuses) {
  int bounded = 0;
  for (const ConfigFieldInfo& f : config_fields()) {
    if (!f.bounds) continue;
    ++bounded;
    ASSERT_TRUE(f.type == FieldType::Integer || f.type == FieldType::Number) << f.name;
    EXPECT_TRUE(f.bounds->contains(json::parse(f.default_json).get<double>())) << f.name;
    if (f.range) {
      EXPECT_TRUE(f.bounds->contains(f.range->min) && f.bounds->contains(f.range->max)) << f.name;
    }
    const double step = f.type == FieldType::Integer ? 1 : 1e-3;
    for (const auto& [end, outside] : {std::pair{f.bounds->min, f.bounds->min - step},
                                       std::pair{f.bounds->max, f.bounds->max + step}}) {
      if (std::isinf(end)) continue;
      const auto text = [&](double v) {
        return f.type == FieldType::Integer ? std::to_string(static_cast<long long>(v)) : json(v).dump();
      };
      StylizeConfig c;
      if (f.name == "radius") c.local_min_radius = 1e-3;  // bounds radius from below
      try {
        set_config_field(c, f.name, text(outside));
        ADD_FAILURE() << f.name << " = " << text(outside) << " was accepted";
      } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find(f.name + " must be " + f.bounds->rule()), std::string::npos) << e.what();
      }
      const bool open = end == f.bounds->min ? f.bounds->min_open : f.bounds->max_open;
      if (!open) {
        EXPECT_NO_THROW(set_config_field(c, f.name, text(end))) << f.name << " = " << text(end);
      }
    }
  }
  EXPECT_GE(bounded, 28);
}

// The fields an edit of which waits for a new run: what the style field,
// the guidance or the run's input is built from, once.
TEST(ConfigFields, RestartFieldsAreTheOnesBuiltOncePerRun) {
  std::set<std::string> restart;
  for (const ConfigFieldInfo& f : config_fields()) {
    EXPECT_EQ(f.restart, field_needs_restart(f.name)) << f.name;
    if (f.restart && f.name.rfind("nsf.", 0) != 0) restart.insert(f.name);
    if (f.name.rfind("nsf.", 0) == 0) {
      EXPECT_TRUE(f.restart) << f.name;
    }
  }
  EXPECT_EQ(restart, (std::set<std::string>{"symmetry", "seed", "model", "vocab", "precision", "threads",
                                            "image_prompt", "target_mesh", "score_model",
                                            "remesh_options.crease_degrees"}));
  EXPECT_FALSE(field_needs_restart("learning_rate"));
  EXPECT_FALSE(field_needs_restart("no_such_field"));
}

// The descriptions are config.h's (and style_field.h's) one-line comments:
// a field whose comment changes there must change in the table too.
TEST(ConfigFields, DescriptionsMatchTheHeaderComments) {
  std::map<std::string, std::string> comments;  // member name -> its ///< comment
  const std::regex member(R"(^\s*[\w:<>, ]+?\s+(\w+)(\s*=[^;]*|\{[^;]*\})?;\s*///<\s*(.*?)\s*$)");
  for (const char* header : {"/engine/stylize/include/r3m/stylize/config.h", "/engine/nsf/include/r3m/nsf/style_field.h"}) {
    std::ifstream in(std::string(R3M_SOURCE_DIR) + header);
    ASSERT_TRUE(in) << header;
    std::smatch m;
    for (std::string line; std::getline(in, line);) {
      if (std::regex_match(line, m, member)) comments.emplace(m[1].str(), m[3].str());
    }
  }
  int checked = 0;
  for (const ConfigFieldInfo& f : config_fields()) {
    if (f.name.rfind("remesh_options.", 0) == 0) continue;  // remesh.h documents them in paragraphs
    const std::string member = f.name.substr(f.name.find('.') == std::string::npos ? 0 : f.name.find('.') + 1);
    const auto it = comments.find(member);
    if (it == comments.end()) continue;
    ++checked;
    EXPECT_EQ(f.description, it->second) << f.name;
  }
  EXPECT_GE(checked, 35) << "the header comments were not found";
}

}  // namespace
}  // namespace r3m
