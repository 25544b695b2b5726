#pragma once
/// The StylizeConfig field table as users see it: one entry per field, in
/// the order and groups of visit_fields (config.cpp), the same list that
/// drives the JSON names. The CLI's options and help and the viewer's
/// hyperparameter widgets and tooltips are built from it.
#include <optional>
#include <string>
#include <vector>

namespace r3m {

/// What a field holds, as its JSON spells it.
enum class FieldType { Integer, Number, Bool, Text, Choice, Rgb, Prompts };

/// The range a user explores (the viewer's slider); validate() holds the hard bounds.
struct FieldRange {
  double min = 0;
  double max = 0;
  bool logarithmic = false;  ///< a log-scale slider (spans decades)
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
};

/// Every field, in visit_fields order; groups are contiguous.
std::vector<ConfigFieldInfo> config_fields();

/// The group names in order of first appearance.
std::vector<std::string> config_field_groups();

/// "integer", "number", "bool", "text", "choice", "rgb" or "prompts".
const char* field_type_name(FieldType type);

}  // namespace r3m
