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

at::Tensor CombinedGuidance::loss(const RenderSet& set) {
  at::Tensor total = at::zeros({});
  for (auto& [weight, guidance] : parts_) total = total + weight * guidance->loss(set);
  return total;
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

at::Tensor ClipGuidance::loss(const RenderSet& set) {
  const at::Tensor mean_embedding = model_.encode_renders(augmented(set)).mean(0);
  return -at::cosine_similarity(mean_embedding, target_, 0);
}

double ClipGuidance::similarity(const at::Tensor& images) const {
  at::NoGradGuard no_grad;
  return at::cosine_similarity(model_.encode_renders(images).mean(0), target_, 0).item<double>();
}

}  // namespace r3m
