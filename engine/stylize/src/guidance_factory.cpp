#include "r3m/stylize/guidance_factory.h"

#include <optional>

#include "r3m/clip/fetch.h"
#include "r3m/core/errors.h"
#include "r3m/guidance/clip_guidance.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"

namespace r3m {

namespace fs = std::filesystem;

bool ClipPaths::exist() const { return fs::is_regular_file(weights) && fs::is_regular_file(vocab); }

ClipPaths clip_paths(const StylizeConfig& config) {
  const fs::path cache = clip::default_cache_dir();
  ClipPaths paths;
  paths.weights =
      config.model.empty() ? cache / clip::known_models().front().weights.file_name : fs::path(config.model);
  paths.vocab = config.vocab.empty() ? cache / clip::vocab_file().file_name : fs::path(config.vocab);
  return paths;
}

bool needs_clip(const StylizeConfig& config) { return !config.prompts.empty() || !config.image_prompt.empty(); }

clip::Clip load_clip(const StylizeConfig& config) {
  const ClipPaths paths = clip_paths(config);
  if (!fs::exists(paths.weights)) {
    throw FileNotFoundError("CLIP weights '" + paths.weights.string() +
                            "' not found; run 'textr3mesh-cli fetch-model ViT-B/32' or pass --model");
  }
  clip::ClipOptions options;
  options.precision = config.precision;  // Auto is resolved by the model
  return clip::Clip::load(paths.weights, paths.vocab, options);
}

std::unique_ptr<Guidance> make_guidance(const StylizeConfig& config, const clip::Clip* model) {
  auto combined = std::make_unique<CombinedGuidance>();
  if (needs_clip(config)) {
    std::optional<clip::Clip> loaded;
    if (!model) model = &loaded.emplace(load_clip(config));
    for (const auto& p : config.prompts) combined->add(p.weight, ClipGuidance::from_text(*model, p.text));
    if (!config.image_prompt.empty()) {
      combined->add(config.image_weight, ClipGuidance::from_image(*model, config.image_prompt));
    }
  }
  if (!config.target_mesh.empty()) {
    combined->add(config.target_weight, std::make_unique<TargetMeshGuidance>(load_mesh(config.target_mesh).mesh));
  }
  if (combined->empty()) throw ConfigError("give a guidance: --prompt TEXT, --image PNG or --target MESH");
  return combined;
}

}  // namespace r3m
