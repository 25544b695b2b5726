#include "r3m/stylize/config.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <type_traits>

#include "r3m/core/errors.h"

namespace r3m {

using nlohmann::json;

void to_json(json& j, const WeightedPrompt& p) { j = {{"text", p.text}, {"weight", p.weight}}; }

namespace {

// Enums by name; NLOHMANN_JSON_SERIALIZE_ENUM would turn an unknown name
// into the first value silently.
constexpr std::pair<CollapseRule, const char*> kCollapseRules[] = {{CollapseRule::kFlat, "flat"},
                                                                   {CollapseRule::kLiteral, "literal"}};
constexpr std::pair<SizingRule, const char*> kSizingRules[] = {{SizingRule::kTargetLength, "target_length"},
                                                               {SizingRule::kPaper, "paper"}};

template <typename Enum, std::size_t N>
void enum_to_json(json& j, Enum e, const std::pair<Enum, const char*> (&names)[N]) {
  for (const auto& [value, name] : names)
    if (value == e) j = name;
}

}  // namespace

void to_json(json& j, const CollapseRule& rule) { enum_to_json(j, rule, kCollapseRules); }
void to_json(json& j, const SizingRule& rule) { enum_to_json(j, rule, kSizingRules); }
void to_json(json& j, const Precision& p) { j = precision_name(p); }

namespace {

// Every field once, by its dotted JSON path. Both directions and the
// unknown-field check are driven from this one list.
template <typename Visit>
void visit_fields(StylizeConfig& c, Visit&& visit) {
  visit("prompts", c.prompts);
  visit("image_prompt", c.image_prompt);
  visit("image_weight", c.image_weight);
  visit("target_mesh", c.target_mesh);
  visit("target_weight", c.target_weight);
  visit("model", c.model);
  visit("vocab", c.vocab);
  visit("precision", c.precision);
  visit("draft", c.draft);
  visit("iterations", c.iterations);
  visit("seed", c.seed);
  visit("learning_rate", c.learning_rate);
  visit("lr_decay", c.lr_decay);
  visit("lr_decay_every", c.lr_decay_every);
  visit("normal_r", c.normal_r);
  visit("n_views", c.n_views);
  visit("view_std", c.view_std);
  visit("center_azim_deg", c.center_azim_deg);
  visit("center_elev_deg", c.center_elev_deg);
  visit("radius", c.radius);
  visit("local_min_radius", c.local_min_radius);
  visit("render_size", c.render_size);
  visit("background", c.background);
  visit("antialias", c.antialias);
  visit("weight_full", c.weight_full);
  visit("weight_local", c.weight_local);
  visit("weight_displ", c.weight_displ);
  visit("density_weight", c.density_weight);
  visit("remesh", c.remesh);
  visit("remesh_every", c.remesh_every);
  visit("prior_every", c.prior_every);
  visit("nsf.sigma", c.nsf.sigma);
  visit("nsf.fourier_features", c.nsf.fourier_features);
  visit("nsf.width", c.nsf.width);
  visit("nsf.base_layers", c.nsf.base_layers);
  visit("nsf.head_layers", c.nsf.head_layers);
  visit("nsf.progressive_encoding", c.nsf.progressive_encoding);
  visit("nsf.max_displacement", c.nsf.max_displacement);
  visit("remesh_options.sizing_rule", c.remesh_options.sizing_rule);
  visit("remesh_options.budget_factor", c.remesh_options.budget_factor);
  visit("remesh_options.growth_per_pass", c.remesh_options.growth_per_pass);
  visit("remesh_options.split_length_factor", c.remesh_options.split_length_factor);
  visit("remesh_options.collapse_short_factor", c.remesh_options.collapse_short_factor);
  visit("remesh_options.max_collapse_fraction", c.remesh_options.max_collapse_fraction);
  visit("remesh_options.curvature_floor", c.remesh_options.sizing.curvature_floor);
  visit("remesh_options.sizing_exponent", c.remesh_options.sizing.exponent);
  visit("remesh_options.sizing_sweeps", c.remesh_options.sizing.smoothing_sweeps);
  visit("remesh_options.min_target_length", c.remesh_options.sizing.min_length);
  visit("remesh_options.alpha", c.remesh_options.alpha);
  visit("remesh_options.beta", c.remesh_options.beta);
  visit("remesh_options.collapse_rule", c.remesh_options.collapse_rule);
  visit("remesh_options.smoothing_sweeps", c.remesh_options.density.smoothing_sweeps);
  visit("remesh_options.kappa_min", c.remesh_options.density.kappa_min);
  visit("remesh_options.kappa_max", c.remesh_options.kappa_max);
  visit("remesh_options.collapse_length_factor", c.remesh_options.collapse_length_factor);
  visit("remesh_options.max_vertices", c.remesh_options.max_vertices);
  visit("remesh_options.min_edge_length", c.remesh_options.min_edge_length);
  visit("remesh_options.max_normal_change_degrees", c.remesh_options.max_normal_change_degrees);
  visit("remesh_options.max_flip_dihedral_degrees", c.remesh_options.max_flip_dihedral_degrees);
  visit("remesh_options.min_angle_degrees", c.remesh_options.min_angle_degrees);
  visit("remesh_options.normal_component", c.remesh_options.density.normal_component);
  visit("remesh_options.split", c.remesh_options.split);
  visit("remesh_options.collapse", c.remesh_options.collapse);
  visit("remesh_options.flip", c.remesh_options.flip);
  visit("remesh_options.relocate", c.remesh_options.relocate);
  visit("remesh_options.continue_surface", c.remesh_options.continue_surface);
  visit("render_every", c.render_every);
  visit("checkpoint_every", c.checkpoint_every);
  visit("threads", c.threads);
}

json::json_pointer pointer_of(const std::string& dotted) {
  std::string path = "/" + dotted;
  for (char& ch : path) ch = ch == '.' ? '/' : ch;
  return json::json_pointer(path);
}

void collect_leaves(const json& j, const std::string& prefix, std::vector<std::string>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string path = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) {
      collect_leaves(*it, path, out);
    } else {
      out.push_back(path);
    }
  }
}

// Configs written before `precision` existed carry a bool `bf16`.
void upgrade_legacy_fields(json& j) {
  if (!j.contains("bf16")) return;
  if (!j["bf16"].is_boolean()) throw ConfigError("config field bf16 has the wrong type: " + j["bf16"].dump());
  if (j.contains("precision"))
    throw ConfigError("config gives both bf16 (replaced) and precision; keep only precision");
  j["precision"] = j["bf16"].get<bool>() ? "bf16" : "fp32";
  j.erase("bf16");
}

void require(bool ok, const std::string& field, const std::string& rule, double value) {
  if (!ok) throw ConfigError(field + " must be " + rule + ", got " + std::to_string(value));
}

// Strict readers, one per field type: JSON's own conversions would wrap -1
// into a uint64, truncate 2.5 into an int and turn true into 1.0.
[[noreturn]] void wrong_value(const std::string& field, const std::string& rule, const json& j) {
  throw ConfigError("config field " + field + " must be " + rule + ", got " + j.dump());
}

void read_field(const std::string& field, const json& j, bool& out) {
  if (!j.is_boolean()) wrong_value(field, "true or false", j);
  out = j.get<bool>();
}

void read_field(const std::string& field, const json& j, std::string& out) {
  if (!j.is_string()) wrong_value(field, "a string", j);
  out = j.get<std::string>();
}

void read_field(const std::string& field, const json& j, double& out) {
  if (!j.is_number()) wrong_value(field, "a number", j);
  out = j.get<double>();
}

void read_field(const std::string& field, const json& j, float& out) {
  if (!j.is_number() || std::fabs(j.get<double>()) > std::numeric_limits<float>::max())
    wrong_value(field, "a number of single precision", j);
  out = j.get<float>();
}

// Integers: JSON integers, or floats with an integral value (1e3), in T's range.
template <typename T>
std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>> read_field(const std::string& field, const json& j,
                                                                               T& out) {
  const std::string rule = "an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                           std::to_string(std::numeric_limits<T>::max()) + "]";
  if (j.is_number_unsigned()) {
    const auto u = j.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) wrong_value(field, rule, j);
    out = static_cast<T>(u);
  } else if (j.is_number_integer()) {
    const auto i = j.get<std::int64_t>();
    if (i < 0 && (std::is_unsigned_v<T> || i < static_cast<std::int64_t>(std::numeric_limits<T>::min())))
      wrong_value(field, rule, j);
    out = static_cast<T>(i);
  } else if (j.is_number_float()) {
    const double d = j.get<double>();
    // 2^64 and 2^63 are exact doubles; max() of the type rounds up to them.
    const double upper = std::ldexp(1.0, std::numeric_limits<T>::digits);
    if (d != std::floor(d) || d < static_cast<double>(std::numeric_limits<T>::min()) || d >= upper)
      wrong_value(field, rule, j);
    out = static_cast<T>(d);
  } else {
    wrong_value(field, rule, j);
  }
}

template <typename Enum, std::size_t N>
void read_enum(const std::string& field, const json& j, Enum& out, const std::pair<Enum, const char*> (&names)[N]) {
  std::string all;
  for (const auto& [value, name] : names) {
    if (j.is_string() && j.get<std::string>() == name) {
      out = value;
      return;
    }
    all += std::string(all.empty() ? "" : " or ") + "\"" + name + "\"";
  }
  wrong_value(field, all, j);
}

void read_field(const std::string& field, const json& j, CollapseRule& out) { read_enum(field, j, out, kCollapseRules); }
void read_field(const std::string& field, const json& j, SizingRule& out) { read_enum(field, j, out, kSizingRules); }
void read_field(const std::string& field, const json& j, Precision& out) {
  if (!j.is_string()) wrong_value(field, "\"auto\", \"fp32\" or \"bf16\"", j);
  out = parse_precision(j.get<std::string>());
}

void read_field(const std::string& field, const json& j, std::array<double, 3>& out) {
  if (!j.is_array() || j.size() != 3) wrong_value(field, "an array of 3 numbers", j);
  for (size_t i = 0; i < 3; ++i) read_field(field, j[i], out[i]);
}

void read_field(const std::string& field, const json& j, std::vector<WeightedPrompt>& out) {
  if (!j.is_array()) wrong_value(field, "an array of prompts", j);
  out.clear();
  for (const json& item : j) {
    WeightedPrompt p;
    if (item.is_string()) {  // "prompts": ["a candle"] is accepted too
      p.text = item.get<std::string>();
    } else if (item.is_object() && item.contains("text")) {
      read_field(field + "[].text", item.at("text"), p.text);
      if (item.contains("weight")) read_field(field + "[].weight", item.at("weight"), p.weight);
    } else {
      wrong_value(field, "an array of strings or {\"text\", \"weight\"} objects", item);
    }
    out.push_back(std::move(p));
  }
}

}  // namespace

void validate(const StylizeConfig& c) {
  require(c.iterations >= 0, "iterations", ">= 0", static_cast<double>(c.iterations));
  require(c.learning_rate > 0, "learning_rate", "> 0", c.learning_rate);
  require(c.lr_decay > 0 && c.lr_decay <= 1, "lr_decay", "in (0,1]", c.lr_decay);
  require(c.lr_decay_every >= 1, "lr_decay_every", ">= 1", static_cast<double>(c.lr_decay_every));
  require(c.normal_r > 0 && c.normal_r < 1, "normal_r", "in (0,1)", c.normal_r);
  require(c.n_views >= 1 && c.n_views <= 64, "n_views", "in [1, 64]", static_cast<double>(c.n_views));
  require(c.view_std > 0, "view_std", "> 0", c.view_std);
  require(c.center_azim_deg >= -360 && c.center_azim_deg <= 360, "center_azim_deg", "in [-360, 360] degrees",
          c.center_azim_deg);
  require(c.center_elev_deg >= -90 && c.center_elev_deg <= 90, "center_elev_deg", "in [-90, 90] degrees",
          c.center_elev_deg);
  // The mesh is normalized into the unit box and the camera's far plane is
  // at 10: beyond 9 it would be clipped away and the loss silently 0.
  require(c.radius > 0 && c.radius <= 9, "radius", "in (0, 9] (the mesh fills the unit box)", c.radius);
  require(c.local_min_radius > 0 && c.local_min_radius <= c.radius, "local_min_radius", "in (0, radius]",
          c.local_min_radius);
  require(c.render_size >= 8 && c.render_size <= 2048, "render_size", "in [8, 2048]",
          static_cast<double>(c.render_size));
  for (double b : c.background) require(b >= 0 && b <= 1, "background", "3 values in [0,1]", b);
  for (const auto& [name, w] : {std::pair{"weight_full", c.weight_full}, {"weight_local", c.weight_local},
                                {"weight_displ", c.weight_displ}, {"density_weight", c.density_weight},
                                {"image_weight", c.image_weight}, {"target_weight", c.target_weight}}) {
    require(w >= 0, name, ">= 0", w);
  }
  for (const auto& p : c.prompts) {
    if (p.text.empty()) throw ConfigError("prompts must not contain an empty prompt");
    require(p.weight >= 0, "prompts[].weight", ">= 0", p.weight);
  }
  require(c.remesh_every >= 1, "remesh_every", ">= 1", static_cast<double>(c.remesh_every));
  require(c.prior_every >= 1, "prior_every", ">= 1", static_cast<double>(c.prior_every));
  require(c.render_every >= 0, "render_every", ">= 0", static_cast<double>(c.render_every));
  require(c.checkpoint_every >= 0, "checkpoint_every", ">= 0", static_cast<double>(c.checkpoint_every));
  require(c.threads >= 0 && c.threads <= 1024, "threads", "in [0, 1024] (0 = all cores)", c.threads);
  require(c.nsf.sigma > 0, "nsf.sigma", "> 0", c.nsf.sigma);
  // Upper bounds keep a typo from allocating gigabytes of network.
  require(c.nsf.fourier_features >= 1 && c.nsf.fourier_features <= 4096, "nsf.fourier_features", "in [1, 4096]",
          static_cast<double>(c.nsf.fourier_features));
  require(c.nsf.width >= 1 && c.nsf.width <= 4096, "nsf.width", "in [1, 4096]", static_cast<double>(c.nsf.width));
  require(c.nsf.base_layers >= 0 && c.nsf.base_layers <= 64, "nsf.base_layers", "in [0, 64]",
          static_cast<double>(c.nsf.base_layers));
  require(c.nsf.head_layers >= 0 && c.nsf.head_layers <= 64, "nsf.head_layers", "in [0, 64]",
          static_cast<double>(c.nsf.head_layers));
  require(c.nsf.max_displacement > 0, "nsf.max_displacement", "> 0", c.nsf.max_displacement);
  try {
    r3m::validate(c.remesh_options);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("remesh_options: ") + e.what());
  }
}

std::string config_to_json(const StylizeConfig& config) {
  json j = json::object();
  StylizeConfig copy = config;
  visit_fields(copy, [&j](const std::string& field, auto& value) { j[pointer_of(field)] = value; });
  return j.dump(2);
}

StylizeConfig config_from_json(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ConfigError(std::string("config is not valid JSON: ") + e.what());
  } catch (const json::out_of_range& e) {  // 1e400
    throw ConfigError(std::string("config holds a number too large for a double: ") + e.what());
  }
  if (!j.is_object()) throw ConfigError("config must be a JSON object");
  upgrade_legacy_fields(j);
  StylizeConfig config;
  std::set<std::string> known;
  visit_fields(config, [&](const std::string& field, auto& value) {
    known.insert(field);
    const auto ptr = pointer_of(field);
    if (j.contains(ptr)) read_field(field, j.at(ptr), value);
  });
  std::vector<std::string> leaves;
  collect_leaves(j, "", leaves);
  for (const auto& leaf : leaves) {
    if (!known.count(leaf)) throw ConfigError("unknown config field '" + leaf + "'");
  }
  validate(config);
  return config;
}

StylizeConfig config_from_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw FileNotFoundError("config '" + path.string() + "' does not exist; check the path");
  if (!std::filesystem::is_regular_file(path, ec))
    throw NotAFileError("config '" + path.string() + "' is not a regular file; give a .json file");
  std::ifstream in(path);
  if (!in) throw FileAccessError("cannot read config '" + path.string() + "'; check its permissions");
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw FileAccessError("reading config '" + path.string() + "' failed");
  try {
    return config_from_json(text);
  } catch (const ConfigError& e) {
    throw ConfigError("config '" + path.string() + "': " + e.what());
  }
}

std::vector<std::string> config_field_names() {
  std::vector<std::string> names;
  StylizeConfig defaults;
  visit_fields(defaults, [&names](const std::string& field, auto&) { names.push_back(field); });
  return names;
}

bool set_config_field(StylizeConfig& config, const std::string& field, const std::string& json_value) {
  if (field == "bf16") {  // replaced by precision; old callers keep working
    if (json_value != "true" && json_value != "false")
      throw ConfigError("bf16 must be true or false, got " + json_value + "; prefer precision auto|fp32|bf16");
    return set_config_field(config, "precision", json_value == "true" ? "bf16" : "fp32");
  }
  json patch = json::object();
  json value;
  try {
    value = json::parse(json_value);
  } catch (const json::out_of_range&) {  // 1e400
    throw ConfigError("config field " + field + " must be a number a double can hold, got " + json_value);
  } catch (const json::parse_error&) {
    // "0,0,0" for an array field, or a bare string such as a prompt.
    value = json_value.find(',') != std::string::npos ? json::parse("[" + json_value + "]", nullptr, false)
                                                      : json(json_value);
    if (value.is_discarded()) value = json_value;
  }
  patch[pointer_of(field)] = value;
  json merged = json::parse(config_to_json(config));
  merged.merge_patch(patch);
  config = config_from_json(merged.dump());  // validates; on error `config` is untouched
  return field_needs_restart(field);
}

bool field_needs_restart(const std::string& field) {
  static const char* const restart_fields[] = {"nsf.",      "seed",    "model",        "vocab",
                                               "precision", "threads", "image_prompt", "target_mesh"};
  for (const char* prefix : restart_fields) {
    if (field.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

}  // namespace r3m
