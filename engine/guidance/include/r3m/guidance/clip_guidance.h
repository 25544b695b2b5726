#pragma once
/// CLIP guidance (paper Eq. 4-8, Text2Mesh "clipavg view"): embeddings of the
/// augmented renders of a set are averaged over views, and the loss is minus
/// their cosine with the prompt's embedding.
#include <string>

#include "r3m/clip/clip.h"
#include "r3m/guidance/augment.h"
#include "r3m/guidance/guidance.h"

namespace r3m {

struct ClipGuidanceOptions {
  PerspectiveAugmentOptions perspective;  ///< augmentation of the full set
  CropAugmentOptions crop;                ///< augmentation of the local set
  bool augment = true;                    ///< off: embed renders as they are (tests, debugging)
};

class ClipGuidance : public Guidance {
 public:
  /// A text prompt; its embedding is computed once.
  static std::unique_ptr<ClipGuidance> from_text(clip::Clip model, const std::string& prompt,
                                                 const ClipGuidanceOptions& options = {});
  /// An image prompt (PNG/JPEG) with CLIP's reference preprocessing.
  static std::unique_ptr<ClipGuidance> from_image(clip::Clip model, const std::string& path,
                                                  const ClipGuidanceOptions& options = {});

  at::Tensor loss(const RenderSet& set) override;
  std::vector<at::Tensor> losses(const std::vector<RenderSet>& sets) override;
  std::string describe() const override { return description_; }
  /// tokens x width x layers per image; the vision tower's parameters.
  GuidanceFootprint footprint() const override;

  /// Cosine of the mean embedding of `images` ([B,3,H,W], no augmentation)
  /// with the target; what the loss maximizes, for reports and tests.
  double similarity(const at::Tensor& images) const;

 private:
  ClipGuidance(clip::Clip model, at::Tensor target, std::string description, const ClipGuidanceOptions& options);
  at::Tensor augmented(const RenderSet& set) const;

  clip::Clip model_;
  at::Tensor target_;  // [D] float32, unit length
  std::string description_;
  ClipGuidanceOptions options_;
};

}  // namespace r3m
