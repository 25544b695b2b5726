#include "r3m/stylize/config.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <type_traits>

#include "r3m/core/errors.h"
#include "r3m/core/printable.h"
#include "r3m/mesh/texture_bake.h"
#include "r3m/stylize/config_fields.h"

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
constexpr std::pair<Symmetry, const char*> kSymmetries[] = {
    {Symmetry::kNone, "none"}, {Symmetry::kX, "x"}, {Symmetry::kY, "y"}, {Symmetry::kZ, "z"}};

template <typename Enum, std::size_t N>
void enum_to_json(json& j, Enum e, const std::pair<Enum, const char*> (&names)[N]) {
  for (const auto& [value, name] : names)
    if (value == e) j = name;
}

}  // namespace

void to_json(json& j, const CollapseRule& rule) { enum_to_json(j, rule, kCollapseRules); }
void to_json(json& j, const SizingRule& rule) { enum_to_json(j, rule, kSizingRules); }
void to_json(json& j, const Symmetry& symmetry) { enum_to_json(j, symmetry, kSymmetries); }
void to_json(json& j, const Precision& p) { j = precision_name(p); }

namespace {

// A field as visit_fields lists it: what users read about it, the values
// validate() accepts, and whether an edit waits for a new run.
struct FieldDoc {
  const char* group;
  const char* name;  // dotted JSON path
  const char* description;
  std::optional<FieldRange> range = std::nullopt;
  bool guidance_input = false;
  std::optional<FieldBounds> bounds = std::nullopt;
  bool restart = false;

  FieldDoc within(FieldBounds b) const {
    FieldDoc d = *this;
    d.bounds = b;
    return d;
  }
  FieldDoc new_run_only() const {
    FieldDoc d = *this;
    d.restart = true;
    return d;
  }
};

constexpr double kUnbounded = std::numeric_limits<double>::infinity();
constexpr std::int64_t kMaxIterations = 1000000;
FieldBounds closed(double lo, double hi, const char* note = "") { return {lo, hi, false, false, note}; }
FieldBounds above_up_to(double lo, double hi, const char* note = "") { return {lo, hi, true, false, note}; }
FieldBounds between(double lo, double hi) { return {lo, hi, true, true}; }
FieldBounds at_least(double lo) { return {lo, kUnbounded}; }
FieldBounds above(double lo) { return {lo, kUnbounded, true}; }

constexpr const char* kGuidance = "Guidance";
constexpr const char* kOptimization = "Optimization";
constexpr const char* kViews = "Views";
constexpr const char* kLoss = "Loss weights";
constexpr const char* kRemeshing = "Remeshing";
constexpr const char* kNsf = "Neural style field";
constexpr const char* kOutputs = "Outputs";

// The style field is built once per run: every field waits for a new one.
// Upper bounds keep a typo from allocating gigabytes of network.
template <typename Nsf, typename Visit>
void visit_nsf_fields(Nsf& n, Visit&& visit_any) {
  const auto visit = [&visit_any](const FieldDoc& doc, auto& value) { visit_any(doc.new_run_only(), value); };
  visit(
      FieldDoc{kNsf, "nsf.sigma", "std of the Fourier matrix B entries (Text2Mesh default)", FieldRange{0.5, 50, true}}
          .within(above(0)),
      n.sigma);
  visit(FieldDoc{kNsf, "nsf.fourier_features", "columns of B; input width is 3 + 2 * this", FieldRange{16, 1024, true}}
            .within(closed(1, 4096)),
        n.fourier_features);
  visit(FieldDoc{kNsf, "nsf.width", "hidden width of every layer", FieldRange{16, 1024, true}}.within(closed(1, 4096)),
        n.width);
  visit(FieldDoc{kNsf, "nsf.base_layers", "256x256 layers after the first (input) layer", FieldRange{1, 10}}.within(
            closed(0, 64)),
        n.base_layers);
  visit(FieldDoc{kNsf, "nsf.head_layers", "hidden layers per head before its output layer", FieldRange{1, 10}}.within(
            closed(0, 64)),
        n.head_layers);
  visit(FieldDoc{kNsf, "nsf.progressive_encoding",
                 "enable frequency i from iteration ~ i * 2 * features / iterations"},
        n.progressive_encoding);
  visit(FieldDoc{kNsf, "nsf.max_displacement", "bound on |d| (paper), applied smoothly: max * tanh(|d| / max)",
                 FieldRange{0.005, 0.5, true}}
            .within(above(0)),
        n.max_displacement);
  visit(FieldDoc{kNsf, "symmetry", "mirror-symmetric style about the plane x, y or z = box center (none: off)"},
        n.symmetry);
}

// When passes run, how many vertices they may add, and the target-length thresholds.
template <typename Config, typename Field>
void visit_remesh_schedule(Config& c, Field&& field) {
  auto& r = c.remesh_options;
  field("remesh", "run remesh passes during optimization", c.remesh);
  field("remesh_every", "n_r: iterations between remesh passes", c.remesh_every, FieldRange{1, 100}, at_least(1));
  field("prior_every", "n_iter: iterations between refreshes of the density prior M'", c.prior_every,
        FieldRange{1, 100}, at_least(1));
  field("remesh_options.sizing_rule", "what selects the edges to split and collapse", r.sizing_rule);
  field("remesh_options.budget_factor", "vertex budget as a multiple of the input's vertex count", r.budget_factor,
        FieldRange{1, 16});
  field("remesh_options.growth_per_pass", "largest growth of the vertex count in one pass (fraction)",
        r.growth_per_pass, FieldRange{0.05, 4});
  field("remesh_options.split_length_factor", "target_length: split edges longer than this times their target",
        r.split_length_factor, FieldRange{1.05, 3});
  field("remesh_options.collapse_short_factor", "target_length: collapse edges shorter than this times their target",
        r.collapse_short_factor, FieldRange{0.1, 0.95});
  field("remesh_options.max_collapse_fraction", "target_length: most collapses in one pass, fraction of vertices",
        r.max_collapse_fraction, FieldRange{0, 0.2});
}

// The sizing field: where the target lengths come from.
template <typename Config, typename Field>
void visit_sizing_fields(Config& c, Field&& field) {
  auto& r = c.remesh_options;
  field("remesh_options.curvature_floor", "sizing: curvature floor as a fraction of the mean curvature",
        r.sizing.curvature_floor, FieldRange{0.01, 10, true});
  field("remesh_options.sizing_exponent", "sizing: h = c / (kappa + floor)^exponent (1/3: least mean normal error)",
        r.sizing.exponent, FieldRange{0, 2});
  field("remesh_options.sizing_sweeps", "sizing: neighbour-averaging half steps over the curvature",
        r.sizing.smoothing_sweeps, FieldRange{0, 10});
  field("remesh_options.min_target_length", "sizing: shortest target, fraction of the largest box side",
        r.sizing.min_length, FieldRange{1e-4, 0.05, true});
  field("remesh_options.edge_bends", "sizing: edges also get a target from their own bend (splits on sharp bends)",
        r.sizing.edge_bends);
  field("remesh_options.input_relative",
        "sizing: targets follow the input's spacing, shorter where M^S outbends the base", r.sizing.input_relative);
  field("remesh_options.tolerance_degrees",
        "sizing: the normal's turn per edge that targets ask for (0 = off)",
        r.sizing.tolerance_degrees, FieldRange{0, 45});
  field("remesh_options.activity_exponent",
        "sizing: targets shrink by the loss residual to this power (0 = off)",
        r.sizing.activity_exponent, FieldRange{0, 2});
  field("remesh_options.activity_max", "sizing: clamp of the relative residual, [1/max, max]",
        r.sizing.activity_max, FieldRange{1, 16, true});
  field("remesh_options.persistence_min",
        "sizing: no split where the push is less steady than this (|mean| / RMS)",
        r.sizing.persistence_min, FieldRange{0, 1});
  field("remesh_options.activity_decay", "sizing: weight of the past in the residual's running moments per iteration",
        r.sizing.activity_decay, FieldRange{0, 0.99});
}

// The paper's criteria, the operations and their quality guards.
template <typename Config, typename Field>
void visit_remesh_operation_fields(Config& c, Field&& field) {
  auto& r = c.remesh_options;
  // Creases are found once, on the run's input: an edit waits for a new run.
  field("remesh_options.crease_degrees",
        "target_length: creases between flat parts bent this much split first (180 = off)", r.crease_degrees,
        FieldRange{1, 180}, std::nullopt, /*restart=*/true);
  field("remesh_options.alpha", "paper: split every edge at a vertex with Kbar/K <= alpha", r.alpha,
        FieldRange{0.05, 0.95});
  field("remesh_options.beta", "collapse threshold on Kbar/K", r.beta, FieldRange{0.05, 10, true});
  field("remesh_options.collapse_rule", "which vertices collapse: flat (Kbar/K >= beta) or literal (<= beta)",
        r.collapse_rule);
  field("remesh_options.smoothing_sweeps", "density: neighbour-averaging sweeps over c_p",
        r.density.smoothing_sweeps, FieldRange{0, 10});
  field("remesh_options.kappa_min", "density: floor of the Kbar/K clamp in the target lengths (Eq. 13)",
        r.density.kappa_min, FieldRange{0.05, 1});
  field("remesh_options.kappa_max", "ceiling of the Kbar/K clamp in the collapse length limit", r.kappa_max,
        FieldRange{1, 8});
  field("remesh_options.collapse_length_factor", "reject a collapse making an edge longer than this x the limit",
        r.collapse_length_factor, FieldRange{1, 3});
  field("remesh_options.max_vertices", "splits stop once the base mesh has this many vertices", r.max_vertices,
        FieldRange{1000, 1000000, true});
  field("remesh_options.min_edge_length", "edges shorter than twice this are not split (fraction of box side)",
        r.min_edge_length, FieldRange{1e-4, 0.05, true});
  field("remesh_options.max_normal_change_degrees", "reject a collapse or flip turning a face normal more (degrees)",
        r.max_normal_change_degrees, FieldRange{10, 90});
  field("remesh_options.max_flip_dihedral_degrees", "do not flip an edge whose faces meet at more (degrees)",
        r.max_flip_dihedral_degrees, FieldRange{0, 90});
  field("remesh_options.min_angle_degrees", "a collapse or flip may not create a smaller face angle (degrees)",
        r.min_angle_degrees, FieldRange{0, 45});
  field("remesh_options.normal_component", "density: c_p from the Laplacian's normal component, not its norm",
        r.density.normal_component);
  field("remesh_options.split", "run the split operation", r.split);
  field("remesh_options.collapse", "run the collapse operation", r.collapse);
  field("remesh_options.flip", "run the flip operation", r.flip);
  field("remesh_options.relocate", "target_length: move new vertices towards their one-ring centroid", r.relocate);
  field("remesh_options.red_green", "target_length: faces split on all edges take the 1:4 pattern", r.red_green);
  field("remesh_options.continue_surface", "place split vertices on the stylized surface their parents spanned",
        r.continue_surface);
}

template <typename Config, typename Visit>
void visit_remesh_fields(Config& c, Visit&& visit) {
  const auto field = [&visit](const char* name, const char* description, auto& value,
                              std::optional<FieldRange> range = std::nullopt,
                              std::optional<FieldBounds> bounds = std::nullopt, bool restart = false) {
    visit(FieldDoc{kRemeshing, name, description, range, false, bounds, restart}, value);
  };
  visit_remesh_schedule(c, field);
  visit_sizing_fields(c, field);
  visit_remesh_operation_fields(c, field);
}

template <typename Config, typename Visit>
void visit_guidance_fields(Config& c, Visit&& visit) {
  const bool in = true;  // guidance_input
  visit(FieldDoc{kGuidance, "prompts", "CLIP text prompts", {}, in}, c.prompts);
  visit(FieldDoc{kGuidance, "image_prompt", "PNG/JPEG for CLIP image guidance (\"\" = none)", {}, in}.new_run_only(),
        c.image_prompt);
  visit(FieldDoc{kGuidance, "image_weight", "weight of the image prompt", FieldRange{0, 10}}.within(at_least(0)),
        c.image_weight);
  visit(FieldDoc{kGuidance, "target_mesh", "mesh for inverse-rendering guidance (\"\" = none)", {}, in}.new_run_only(),
        c.target_mesh);
  visit(
      FieldDoc{kGuidance, "target_weight", "weight of the target-mesh guidance", FieldRange{0, 10}}.within(at_least(0)),
      c.target_weight);
  visit(FieldDoc{kGuidance, "model", "CLIP weights file (any supported format)", {}, in}.new_run_only(), c.model);
  visit(FieldDoc{kGuidance, "vocab", "CLIP BPE vocabulary (.txt.gz)", {}, in}.new_run_only(), c.vocab);
  visit(FieldDoc{kGuidance, "precision", "CLIP and NSF matmuls: auto (bf16 on native CPUs), fp32, bf16"}.new_run_only(),
        c.precision);
  visit(FieldDoc{kGuidance, "draft", "live-preview preset: at most 2 views per set (~2x faster CLIP)"}, c.draft);
}

template <typename Config, typename Visit>
void visit_optimization_fields(Config& c, Visit&& visit) {
  // Upper bounds catch typos that would otherwise run without a word: a
  // rate past 1 throws Adam's steps off the unit box (the tanh-bounded
  // displacement saturates and the mesh stops deforming), and a million
  // iterations is days at the fastest settings.
  visit(FieldDoc{kOptimization, "iterations", "total iterations", FieldRange{1, 10000, true}}.within(
            closed(0, kMaxIterations)),
        c.iterations);
  visit(FieldDoc{kOptimization, "seed", "seeds the NSF, the views and the augmentations"}.new_run_only(), c.seed);
  visit(FieldDoc{kOptimization, "learning_rate", "Adam learning rate", FieldRange{1e-5, 1e-1, true}}.within(
            above_up_to(0, 1, "(the default is 5e-4)")),
        c.learning_rate);
  visit(FieldDoc{kOptimization, "lr_decay", "learning rate factor every lr_decay_every iterations", FieldRange{0.5, 1}}
            .within(above_up_to(0, 1)),
        c.lr_decay);
  visit(FieldDoc{kOptimization, "lr_decay_every", "iterations between decays", FieldRange{1, 1000, true}}.within(
            at_least(1)),
        c.lr_decay_every);
  visit(FieldDoc{kOptimization, "normal_r", "r of the displacement schedule lambda = (1 - r)^((i-1)/100)",
                 FieldRange{0.01, 0.99}}
            .within(between(0, 1)),
        c.normal_r);
}

template <typename Config, typename Visit>
void visit_view_fields(Config& c, Visit&& visit) {
  visit(FieldDoc{kViews, "n_views", "n_theta views per set", FieldRange{1, 16}}.within(closed(1, 64)), c.n_views);
  visit(FieldDoc{kViews, "view_std", "spread of the front-view sampler", FieldRange{0.5, 10}}.within(above(0)),
        c.view_std);
  visit(FieldDoc{kViews, "center_azim_deg", "front-view center azimuth, degrees", FieldRange{-180, 180}}.within(
            closed(-360, 360, "degrees")),
        c.center_azim_deg);
  visit(FieldDoc{kViews, "center_elev_deg", "front-view center elevation, degrees", FieldRange{-89, 89}}.within(
            closed(-90, 90, "degrees")),
        c.center_elev_deg);
  // The mesh is normalized into the unit box and the camera's far plane is
  // at 10: beyond 9 it would be clipped away and the loss silently 0.
  visit(FieldDoc{kViews, "radius", "camera distance of the full set", FieldRange{0.5, 5}}.within(
            above_up_to(0, 9, "(the mesh fills the unit box)")),
        c.radius);
  visit(FieldDoc{kViews, "local_min_radius", "local/displ radii ~ U(local_min_radius, radius)", FieldRange{0.1, 5}},
        c.local_min_radius);
  visit(
      FieldDoc{kViews, "render_size", "render resolution (CLIP's input size for ViT-B/32)", FieldRange{32, 512}}.within(
          closed(8, 2048)),
      c.render_size);
  visit(FieldDoc{kViews, "background", "render background (white)"}, c.background);
  visit(FieldDoc{kViews, "antialias", "silhouette gradients (false = Text2Mesh-exact renders)"}, c.antialias);
}

template <typename Config, typename Visit>
void visit_loss_fields(Config& c, Visit&& visit) {
  visit(FieldDoc{kLoss, "weight_full", "w_s of the full set", FieldRange{0, 10}}.within(at_least(0)), c.weight_full);
  visit(FieldDoc{kLoss, "weight_local", "w_s of the local set", FieldRange{0, 10}}.within(at_least(0)), c.weight_local);
  visit(FieldDoc{kLoss, "weight_displ", "w_s of the grey displ set", FieldRange{0, 10}}.within(at_least(0)),
        c.weight_displ);
  visit(FieldDoc{kLoss, "density_weight", "w_E of the adaptive density energy (0 disables it)", FieldRange{0, 200}}
            .within(at_least(0)),
        c.density_weight);
  visit(FieldDoc{kLoss, "density_paper_norm", "E_a as Eq. 15 prints it, (1/n')||l - l'|| (the paper preset; w_E = 150)"},
        c.density_paper_norm);
}

template <typename Config, typename Visit>
void visit_output_fields(Config& c, Visit&& visit) {
  visit(FieldDoc{kOutputs, "render_every", "iterations between render grids (0 = only at the end)", FieldRange{0, 1000}}
            .within(at_least(0)),
        c.render_every);
  visit(FieldDoc{kOutputs, "checkpoint_every", "iterations between checkpoints (0 = only at the end)",
                 FieldRange{0, 1000}}
            .within(at_least(0)),
        c.checkpoint_every);
  visit(FieldDoc{kOutputs, "score_model",
                 "CLIP weights that score the run (MES) every render_every iterations (\"\" = none)"}
            .new_run_only(),
        c.score_model);
  visit(FieldDoc{kOutputs, "threads", "libtorch threads (0 = all cores)", FieldRange{0, 64}}
            .within(closed(0, 1024, "(0 = all cores)"))
            .new_run_only(),
        c.threads);
  visit(FieldDoc{kOutputs, "memory_check", "fit the run to free memory: cap remesh budgets, refuse what cannot fit"},
        c.memory_check);
  // No slider range: most values between two powers of two are invalid.
  visit(FieldDoc{kOutputs, "texture", "baked texture size for textured/ (0 = none; a power of two in [16, 8192])"},
        c.texture);
}

// Every field once, by its dotted JSON path, with its group, description
// (config.h's comment; remesh fields: the first clause of remesh.h's), the
// range users explore, the hard bounds validate() checks and whether an
// edit waits for a new run. JSON in both directions, the unknown-field
// check, validate() and config_fields() are driven from this one list.
template <typename Config, typename Visit>
void visit_fields(Config& c, Visit&& visit) {
  visit_guidance_fields(c, visit);
  visit_optimization_fields(c, visit);
  visit_view_fields(c, visit);
  visit_loss_fields(c, visit);
  visit_remesh_fields(c, visit);
  visit_nsf_fields(c.nsf, visit);
  visit_output_fields(c, visit);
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
  if (!ok) throw ConfigError(field + " must be " + rule + ", got " + json(value).dump());  // 1e+30, not 31 digits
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
void read_field(const std::string& field, const json& j, Symmetry& out) { read_enum(field, j, out, kSymmetries); }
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
  // The table's bounds (visit_fields), then what relates fields or lists.
  visit_fields(c, [](const FieldDoc& f, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (f.bounds && !f.bounds->contains(static_cast<double>(value))) require(false, f.name, f.bounds->rule(), value);
    }
  });
  require(c.local_min_radius > 0 && c.local_min_radius <= c.radius, "local_min_radius", "in (0, radius]",
          c.local_min_radius);
  for (double b : c.background) require(b >= 0 && b <= 1, "background", "3 values in [0,1]", b);
  for (const auto& p : c.prompts) {
    if (p.text.empty()) throw ConfigError("prompts must not contain an empty prompt");
    require(p.weight >= 0, "prompts[].weight", ">= 0", p.weight);
  }
  if (c.texture != 0 && !is_valid_texture_size(c.texture))
    throw ConfigError("texture must be 0 (none) or a power of two from 16 to 8192 (e.g. 1024), got " +
                      std::to_string(c.texture));
  try {
    r3m::validate(c.remesh_options);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("remesh_options: ") + e.what());
  }
}

const std::vector<std::string>& preset_names() {
  static const std::vector<std::string> names = {"adaptive", "paper"};
  return names;
}

void apply_preset(StylizeConfig& c, const std::string& name) {
  const StylizeConfig defaults;
  if (name != "adaptive" && name != "paper") {
    std::string valid;
    for (const std::string& n : preset_names()) valid += (valid.empty() ? "" : ", ") + n;
    throw ConfigError("unknown preset '" + name + "'; use one of: " + valid);
  }
  c.remesh = true;
  c.remesh_options = defaults.remesh_options;
  c.density_weight = defaults.density_weight;
  c.density_paper_norm = false;
  if (name == "adaptive") return;
  RemeshOptions& r = c.remesh_options;
  r.sizing_rule = SizingRule::kPaper;
  r.split = r.collapse = r.flip = true;
  // Collapse at Kbar/K >= beta = 2 (flat): METHOD-NOTES' reading of 3.4, whose
  // literal formula selects the same vertices as the split.
  r.collapse_rule = CollapseRule::kFlat;
  r.red_green = false;
  r.relocate = false;
  r.continue_surface = false;
  r.sizing.activity_exponent = 0.f;
  c.density_weight = 150;  // the paper's w_E on Eq. 15's 1/n' norm
  c.density_paper_norm = true;
}

std::string config_to_json(const StylizeConfig& config) {
  json j = json::object();
  visit_fields(config, [&j](const FieldDoc& f, const auto& value) { j[pointer_of(f.name)] = value; });
  return j.dump(2);
}

std::map<std::string, std::string> config_field_values(const StylizeConfig& config) {
  std::map<std::string, std::string> values;
  visit_fields(config, [&values](const FieldDoc& f, const auto& value) { values.emplace(f.name, json(value).dump()); });
  return values;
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
  visit_fields(config, [&](const FieldDoc& f, auto& value) {
    const std::string field = f.name;
    known.insert(field);
    const auto ptr = pointer_of(field);
    if (j.contains(ptr)) read_field(field, j.at(ptr), value);
  });
  std::vector<std::string> leaves;
  collect_leaves(j, "", leaves);
  for (const auto& leaf : leaves) {
    if (!known.count(leaf)) throw ConfigError("unknown config field '" + printable(leaf, 80) + "'");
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
  visit_fields(defaults, [&names](const FieldDoc& f, auto&) { names.emplace_back(f.name); });
  return names;
}

namespace {

// What a C++ field type looks like to a user, and the names an enum takes.
template <typename T>
FieldType type_of(const T&) {
  if constexpr (std::is_same_v<T, bool>) return FieldType::Bool;
  else if constexpr (std::is_integral_v<T>) return FieldType::Integer;
  else if constexpr (std::is_floating_point_v<T>) return FieldType::Number;
  else if constexpr (std::is_same_v<T, std::string>) return FieldType::Text;
  else if constexpr (std::is_same_v<T, std::array<double, 3>>) return FieldType::Rgb;
  else if constexpr (std::is_same_v<T, std::vector<WeightedPrompt>>) return FieldType::Prompts;
  else return FieldType::Choice;
}

template <typename Enum, std::size_t N>
std::vector<std::string> names_of(const std::pair<Enum, const char*> (&names)[N]) {
  std::vector<std::string> out;
  for (const auto& entry : names) out.emplace_back(entry.second);
  return out;
}

template <typename T>
std::vector<std::string> choices_of(const T&) {
  if constexpr (std::is_same_v<T, CollapseRule>) return names_of(kCollapseRules);
  else if constexpr (std::is_same_v<T, SizingRule>) return names_of(kSizingRules);
  else if constexpr (std::is_same_v<T, Symmetry>) return names_of(kSymmetries);
  else if constexpr (std::is_same_v<T, Precision>) return {"auto", "fp32", "bf16"};
  else return {};
}

}  // namespace

namespace {

std::string bound_text(double x) {
  if (std::floor(x) == x && std::abs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  return json(x).dump();
}

}  // namespace

std::string FieldBounds::rule() const {
  std::string text;
  if (std::isinf(max)) {
    text = (min_open ? "> " : ">= ") + bound_text(min);
  } else {
    text =
        std::string("in ") + (min_open ? "(" : "[") + bound_text(min) + ", " + bound_text(max) + (max_open ? ")" : "]");
  }
  return *note ? text + " " + note : text;
}

std::vector<ConfigFieldInfo> config_fields() {
  std::vector<ConfigFieldInfo> fields;
  StylizeConfig defaults;
  visit_fields(defaults, [&fields](const FieldDoc& f, auto& value) {
    fields.push_back({f.name, f.group, f.description, type_of(value), json(value).dump(), choices_of(value), f.range,
                      f.guidance_input, f.bounds, f.restart});
  });
  return fields;
}

std::vector<std::string> config_field_groups() {
  std::vector<std::string> groups;
  for (const ConfigFieldInfo& f : config_fields()) {
    if (groups.empty() || groups.back() != f.group) groups.push_back(f.group);
  }
  return groups;
}

const char* field_type_name(FieldType type) {
  switch (type) {
    case FieldType::Integer: return "integer";
    case FieldType::Number: return "number";
    case FieldType::Bool: return "bool";
    case FieldType::Text: return "text";
    case FieldType::Choice: return "choice";
    case FieldType::Rgb: return "rgb";
    case FieldType::Prompts: return "prompts";
  }
  return "text";
}

namespace {

// A value as the panel or the CLI gives it: JSON, else a comma list (an
// array field), else the bare text (a prompt, a path).
json edit_value(const std::string& field, const std::string& json_value) {
  json value;
  try {
    value = json::parse(json_value);
  } catch (const json::out_of_range&) {  // 1e400
    throw ConfigError("config field " + field + " must be a number a double can hold, got " + printable(json_value, 80));
  } catch (const json::parse_error&) {
    value = json_value.find(',') != std::string::npos ? json::parse("[" + json_value + "]", nullptr, false)
                                                      : json(json_value);
    if (value.is_discarded()) value = json_value;
  }
  try {
    (void)value.dump();  // throws on text that is not UTF-8, which no file could hold
  } catch (const json::type_error&) {
    throw ConfigError("config field " + field + " must be UTF-8 text, got " + printable(json_value, 80));
  }
  return value;
}

}  // namespace

ConfigEdit parse_config_edit(const std::string& field, const std::string& json_value) {
  if (field == "bf16") {  // replaced by precision; old callers keep working
    if (json_value != "true" && json_value != "false")
      throw ConfigError("bf16 must be true or false, got " + printable(json_value, 80) +
                        "; prefer precision auto|fp32|bf16");
    return parse_config_edit("precision", json_value == "true" ? "bf16" : "fp32");
  }
  static const std::vector<std::string> names = config_field_names();
  if (std::find(names.begin(), names.end(), field) == names.end())
    throw ConfigError("unknown config field '" + printable(field, 80) + "'; `stylize --help-all` lists them");
  const json value = edit_value(field, json_value);
  ConfigEdit edit{field, json_value, {}, field_needs_restart(field)};
  StylizeConfig scratch;
  visit_fields(scratch, [&](const FieldDoc& f, auto& member) {
    if (field != f.name) return;
    read_field(field, value, member);
    edit.value = member;
  });
  return edit;
}

void apply_config_edit(StylizeConfig& config, const ConfigEdit& edit) {
  StylizeConfig next = config;
  visit_fields(next, [&](const FieldDoc& f, auto& member) {
    if (edit.field == f.name) member = std::any_cast<std::decay_t<decltype(member)>>(edit.value);
  });
  validate(next);
  config = std::move(next);
}

bool set_config_field(StylizeConfig& config, const std::string& field, const std::string& json_value) {
  const ConfigEdit edit = parse_config_edit(field, json_value);
  apply_config_edit(config, edit);
  return edit.restart;
}

namespace {

// The table's entry of a field (nullptr for a name it does not have).
const ConfigFieldInfo* field_info(const std::string& field) {
  static const std::vector<ConfigFieldInfo> fields = config_fields();
  const auto it = std::find_if(fields.begin(), fields.end(), [&](const ConfigFieldInfo& f) { return f.name == field; });
  return it == fields.end() ? nullptr : &*it;
}

}  // namespace

bool field_applies_live(const std::string& field) {
  const ConfigFieldInfo* f = field_info(field);
  return !f || !f->restart || f->guidance_input;
}

bool field_needs_restart(const std::string& field) {
  const ConfigFieldInfo* f = field_info(field);
  return f && f->restart;
}

}  // namespace r3m
