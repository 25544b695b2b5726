#include "r3m/guidance/clip_guidance.h"

#include <ATen/ATen.h>

#include <random>

namespace r3m {

namespace {
at::Tensor unit(const at::Tensor& v) { return v / v.norm(); }
}  // namespace

void CombinedGuidance::add(double weight, std::unique_ptr<Guidance> guidance) {
  parts_.emplace_back(weight, std::move(guidance));
}

at::Tensor CombinedGuidance::loss(const RenderSet& set) { return losses({set})[0]; }

std::vector<at::Tensor> CombinedGuidance::losses(const std::vector<RenderSet>& sets) {
  std::vector<at::Tensor> totals(sets.size(), at::zeros({}));
  for (auto& [weight, guidance] : parts_) {
    const std::vector<at::Tensor> part = guidance->losses(sets);
    for (size_t s = 0; s < sets.size(); ++s) totals[s] = totals[s] + weight * part[s];
  }
  return totals;
}

GuidanceFootprint CombinedGuidance::footprint() const {
  GuidanceFootprint sum;
  for (const auto& part : parts_) {
    const GuidanceFootprint f = part.second->footprint();
    sum.elements_per_image += f.elements_per_image;
    sum.parameters += f.parameters;
  }
  return sum;
}

std::string CombinedGuidance::describe() const {
  std::string out;
  for (const auto& [weight, guidance] : parts_) {
    out += (out.empty() ? "" : " + ") + std::to_string(weight).substr(0, 4) + " x " + guidance->describe();
  }
  return out;
}

ClipGuidance::ClipGuidance(clip::Clip model, at::Tensor target, std::string description,
                           const ClipGuidanceOptions& options)
    : model_(std::move(model)), target_(unit(target)), description_(std::move(description)), options_(options) {}

std::unique_ptr<ClipGuidance> ClipGuidance::from_text(clip::Clip model, const std::string& prompt,
                                                      const ClipGuidanceOptions& options) {
  at::Tensor target = model.text_embedding(prompt);
  return std::unique_ptr<ClipGuidance>(
      new ClipGuidance(std::move(model), std::move(target), "clip text '" + prompt + "'", options));
}

std::unique_ptr<ClipGuidance> ClipGuidance::from_image(clip::Clip model, const std::string& path,
                                                       const ClipGuidanceOptions& options) {
  at::Tensor target = model.image_file_embedding(path);
  return std::unique_ptr<ClipGuidance>(
      new ClipGuidance(std::move(model), std::move(target), "clip image '" + path + "'", options));
}

at::Tensor ClipGuidance::augmented(const RenderSet& set) const {
  if (!options_.augment) return set.images;
  std::mt19937_64 rng(set.seed);
  switch (set.kind) {
    case RenderSetKind::Full:
      return random_perspective(set.images, options_.perspective, rng);
    case RenderSetKind::Local:
      return random_resized_crop(set.images, options_.crop, rng);
    case RenderSetKind::Displ:
      break;
  }
  return set.images;
}

at::Tensor ClipGuidance::loss(const RenderSet& set) { return losses({set})[0]; }

std::vector<at::Tensor> ClipGuidance::losses(const std::vector<RenderSet>& sets) {
  std::vector<at::Tensor> images;
  for (const RenderSet& set : sets) images.push_back(augmented(set));
  for (const at::Tensor& batch : images) {  // one batch needs one image size
    if (!batch.sizes().slice(1).equals(images.front().sizes().slice(1))) return Guidance::losses(sets);
  }
  const at::Tensor embeddings = model_.encode_renders(images.size() == 1 ? images.front() : at::cat(images));
  std::vector<at::Tensor> out;
  int64_t row = 0;
  for (const at::Tensor& batch : images) {
    const at::Tensor mean_embedding = embeddings.narrow(0, row, batch.size(0)).mean(0);
    out.push_back(-at::cosine_similarity(mean_embedding, target_, 0));
    row += batch.size(0);
  }
  return out;
}

GuidanceFootprint ClipGuidance::footprint() const {
  const clip::ClipHParams& h = model_.model().hparams();
  const std::int64_t grid = h.vision_patch_size > 0 ? h.image_resolution / h.vision_patch_size : 0;
  // A residual block holds 12 width^2 weights (attention 4, MLP 8); conv1 the patches'.
  const std::int64_t parameters = h.vision_layers * 12 * h.vision_width * h.vision_width +
                                  3 * h.vision_patch_size * h.vision_patch_size * h.vision_width;
  return {(grid * grid + 1) * h.vision_width * h.vision_layers, parameters};
}

double ClipGuidance::similarity(const at::Tensor& images) const {
  at::NoGradGuard no_grad;
  return at::cosine_similarity(model_.encode_renders(images).mean(0), target_, 0).item<double>();
}

}  // namespace r3m
