#include "r3m/stylize/guidance_factory.h"

#include <optional>

#include "r3m/clip/fetch.h"
#include "r3m/core/errors.h"
#include "r3m/eval/mes.h"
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
  paths.vocab = clip::vocab_path(config.vocab);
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
    const std::string name = fs::path(config.target_mesh).filename().string();
    combined->add(config.target_weight, std::make_unique<TargetMeshGuidance>(load_mesh(config.target_mesh).mesh, name));
  }
  if (combined->empty()) throw ConfigError("give a guidance: --prompt TEXT, --image PNG or --target MESH");
  return combined;
}

MeshScorer make_scorer(const StylizeConfig& config) {
  if (config.score_model.empty()) return {};
  if (config.prompts.empty())
    throw ConfigError("score_model scores against text prompts and this run has no text prompt; give --prompt or drop score_model");
  if (!fs::is_regular_file(config.score_model))
    throw FileNotFoundError("score_model '" + config.score_model + "' not found; pass an existing CLIP weights file");
  // fp32 whatever the run's precision: the run's scores equal `evaluate`'s (also fp32 by default).
  auto model = std::make_shared<const clip::Clip>(
      clip::Clip::load(config.score_model, clip_paths(config).vocab, clip::ClipOptions{Precision::Float32}));
  std::vector<std::string> texts;
  std::vector<double> weights;
  for (const auto& p : config.prompts) {
    texts.push_back(p.text);
    weights.push_back(p.weight);
  }
  double weight_sum = 0;
  for (double w : weights) weight_sum += w;
  return [model, texts, weights, weight_sum](const at::Tensor& vertices, const at::Tensor& faces,
                                             const at::Tensor& colors) {
    const std::vector<MesScore> scores =
        score_renders(mes_renders(vertices, faces, colors, mes_render_size(*model)), *model, texts);
    double sum = 0;
    for (std::size_t i = 0; i < scores.size(); ++i) sum += (weight_sum > 0 ? weights[i] : 1.0) * scores[i].mean;
    return sum / (weight_sum > 0 ? weight_sum : static_cast<double>(scores.size()));
  };
}

}  // namespace r3m
