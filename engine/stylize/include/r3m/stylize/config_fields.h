#pragma once
/// The StylizeConfig field table as users see it: one entry per field, in
/// the order and groups of visit_fields (config.cpp), the same list that
/// drives the JSON names. The CLI's options and help and the viewer's
/// hyperparameter widgets and tooltips are built from it.
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace r3m {

/// What a field holds, as its JSON spells it.
enum class FieldType { Integer, Number, Bool, Text, Choice, Rgb, Prompts };

/// The range a user explores (the viewer's slider); FieldBounds are the hard ones.
struct FieldRange {
  double min = 0;
  double max = 0;
  bool logarithmic = false;  ///< a log-scale slider (spans decades)
};

/// The values validate() accepts for a number, and how its error states them.
struct FieldBounds {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;  ///< (min rather than [min, max) rather than max]
  const char* note = "";                    ///< said after the rule: "(0 = all cores)"

  bool contains(double value) const {
    return (min_open ? value > min : value >= min) && (max_open ? value < max : value <= max);
  }
  /// "in (0, 1] (the default is 5e-4)", ">= 1", "> 0".
  std::string rule() const;
};

struct ConfigFieldInfo {
  std::string name;                  ///< dotted JSON path ("nsf.sigma")
  std::string group;                 ///< "Optimization", "Views", ... (the viewer's tree nodes)
  std::string description;           ///< one line, as config.h comments the field
  FieldType type = FieldType::Text;  ///< what the value is
  std::string default_json;          ///< the StylizeConfig{} value as JSON ("0.0005")
  std::vector<std::string> choices;  ///< the names a Choice field takes
  std::optional<FieldRange> range;   ///< where a field has one
  bool guidance_input = false;       ///< set by the guidance inputs (--prompt, the prompt panel), not as a field
  std::optional<FieldBounds> bounds;  ///< the hard bounds validate() checks, where a number has them
  bool restart = false;               ///< takes effect only in a new run (field_needs_restart)
};

/// Every field, in visit_fields order; groups are contiguous.
std::vector<ConfigFieldInfo> config_fields();

/// The group names in order of first appearance.
std::vector<std::string> config_field_groups();

/// "integer", "number", "bool", "text", "choice", "rgb" or "prompts".
const char* field_type_name(FieldType type);

}  // namespace r3m
