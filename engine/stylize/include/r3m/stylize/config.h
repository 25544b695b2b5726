#pragma once
/// Every hyperparameter of a stylization run, with its paper / Text2Mesh
/// default, in one struct that round-trips through JSON.
#include <any>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "r3m/core/precision.h"
#include "r3m/nsf/style_field.h"
#include "r3m/remesh/density_energy.h"
#include "r3m/remesh/remesh.h"

namespace r3m {

/// A text prompt and its weight in the combined guidance.
struct WeightedPrompt {
  std::string text;
  double weight = 1.0;
};

struct StylizeConfig {
  // Guidance: text prompts, an image prompt, and/or a target mesh.
  std::vector<WeightedPrompt> prompts;  ///< CLIP text prompts
  std::string image_prompt;             ///< PNG/JPEG for CLIP image guidance ("" = none)
  double image_weight = 1.0;            ///< weight of the image prompt
  std::string target_mesh;              ///< mesh for inverse-rendering guidance ("" = none)
  double target_weight = 1.0;           ///< weight of the target-mesh guidance
  std::string model;                    ///< CLIP weights file (any supported format)
  std::string vocab;                    ///< CLIP BPE vocabulary (.txt.gz)
  Precision precision = Precision::Auto;  ///< CLIP and NSF matmuls: auto (bf16 on native CPUs), fp32, bf16
  bool draft = false;                     ///< live-preview preset: at most 2 views per set (~2x faster CLIP)

  // Optimization (Text2Mesh demos).
  int64_t iterations = 1500;     ///< total iterations
  std::uint64_t seed = 0;        ///< seeds the NSF, the views and the augmentations
  double learning_rate = 5e-4;   ///< Adam learning rate
  double lr_decay = 0.9;         ///< learning rate factor every lr_decay_every iterations
  int64_t lr_decay_every = 100;  ///< iterations between decays
  double normal_r = 0.4;         ///< r of the displacement schedule lambda = (1 - r)^((i-1)/100)

  // Views (section 3.2).
  int64_t n_views = 5;            ///< n_theta views per set
  double view_std = 4.0;          ///< spread of the front-view sampler
  double center_azim_deg = 0.0;   ///< front-view center azimuth, degrees
  double center_elev_deg = 0.0;   ///< front-view center elevation, degrees
  double radius = 1.5;            ///< camera distance of the full set
  double local_min_radius = 1.0;  ///< local/displ radii ~ U(local_min_radius, radius)
  int64_t render_size = 224;      ///< render resolution (CLIP's input size for ViT-B/32)
  std::array<double, 3> background{1.0, 1.0, 1.0};  ///< render background (white)
  bool antialias = true;          ///< silhouette gradients (false = Text2Mesh-exact renders)

  // Loss weights (Eq. 8 and 15).
  double weight_full = 1.0;     ///< w_s of the full set
  double weight_local = 1.0;    ///< w_s of the local set
  double weight_displ = 1.0;    ///< w_s of the grey displ set
  double density_weight = kDefaultDensityWeight;  ///< w_E of the adaptive density energy (0 disables it)
  bool density_paper_norm = false;  ///< E_a as Eq. 15 prints it, (1/n')||l - l'|| (the paper preset; w_E = 150)

  // Remeshing (section 3.4).
  bool remesh = true;          ///< run remesh passes during optimization
  int64_t remesh_every = 10;   ///< n_r: iterations between remesh passes
  int64_t prior_every = 10;    ///< n_iter: iterations between refreshes of the density prior M'
  NsfOptions nsf;              ///< the style field (its seed is overridden by `seed`)
  RemeshOptions remesh_options;  ///< split / collapse / flip thresholds

  // Outputs.
  int64_t render_every = 100;      ///< iterations between render grids (0 = only at the end)
  int64_t checkpoint_every = 100;  ///< iterations between checkpoints (0 = only at the end)
  /// CLIP weights that score the run (MES, docs/evaluate.md) every
  /// render_every iterations and at the end ("" = no score). May differ from `model`.
  std::string score_model;
  int threads = 0;                 ///< libtorch threads (0 = all cores)
  bool memory_check = true;        ///< fit the run to free memory: cap remesh budgets, refuse what cannot fit
  int64_t texture = 0;             ///< baked texture size for textured/ (0 = none; a power of two in [16, 8192])
};

/// Throws ConfigError naming the first invalid field ("learning_rate must be > 0, got -1").
void validate(const StylizeConfig& config);

/// The presets apply_preset knows, in the order help texts list them:
/// "adaptive" (this project's remeshing, the defaults) and "paper" (sections
/// 3.3-3.4 as written: alpha/beta splits, collapses at flat vertices
/// (METHOD-NOTES' reading of the collapse rule) and flips
/// every n_r, E_a as Eq. 15 at w_E = 150 every n_iter; no sizing field,
/// red-green or surface continuation).
const std::vector<std::string>& preset_names();

/// Sets the remeshing and density-energy fields of `config` to preset
/// `name` (the rest is untouched). Throws ConfigError listing the valid names.
void apply_preset(StylizeConfig& config, const std::string& name);

/// Pretty-printed JSON of every field.
std::string config_to_json(const StylizeConfig& config);

/// Parses JSON (a subset of fields is fine: the rest keep their defaults).
/// Throws ConfigError naming an unknown or mistyped field, then validates.
StylizeConfig config_from_json(const std::string& json);

/// config_from_json of a file; throws FileNotFoundError when it cannot be read.
StylizeConfig config_from_file(const std::filesystem::path& path);

/// Dotted names of every field ("learning_rate", "nsf.sigma", ...).
std::vector<std::string> config_field_names();

/// Every field's value as JSON text, by dotted name (what config_to_json
/// writes, without building the document).
std::map<std::string, std::string> config_field_values(const StylizeConfig& config);

/// One field's new value, parsed and type-checked once where it enters (the
/// viewer's panel, the CLI), then applied to any number of configs (the
/// viewer's, the session's) without JSON.
struct ConfigEdit {
  std::string field;       ///< dotted name ("nsf.sigma")
  std::string json_value;  ///< as given, for the run's events
  std::any value;          ///< in the field's own C++ type
  bool restart = false;    ///< the change only takes effect in a new run
};

/// Parses a JSON value ("0.001"; a bare string or a comma list is taken as
/// the text or the array) for `field`. Throws ConfigError for an unknown
/// field or a value of the wrong type; the bounds are apply_config_edit's.
ConfigEdit parse_config_edit(const std::string& field, const std::string& json_value);

/// Applies `edit` and validates the result; on ConfigError `config` is untouched.
void apply_config_edit(StylizeConfig& config, const ConfigEdit& edit);

/// parse_config_edit then apply_config_edit, as one call. Returns true when
/// the change only takes effect after a restart (the field shapes the NSF or
/// the inputs).
bool set_config_field(StylizeConfig& config, const std::string& field, const std::string& json_value);

/// Whether a field only takes effect after a restart (what set_config_field returns).
bool field_needs_restart(const std::string& field);

/// Whether a live session applies an edit of `field`: every field that does
/// not need a restart, and the guidance inputs (prompts, image_prompt,
/// target_mesh, model, vocab), which arrive with Session::set_guidance.
bool field_applies_live(const std::string& field);

}  // namespace r3m
