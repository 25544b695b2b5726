#pragma once
/// What steers the stylization: a loss over one render set of the stylized
/// mesh. Three kinds: a CLIP text prompt, a CLIP image prompt, and a target
/// mesh (inverse rendering without CLIP). Several combine with weights.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "r3m/render/camera.h"
#include "r3m/render/renderer.h"
#include "r3m/render/views.h"

namespace r3m {

/// One render set of the stylized mesh M^S, as a guidance sees it.
struct RenderSet {
  RenderSetKind kind = RenderSetKind::Full;
  at::Tensor images;        ///< [B,3,H,W] float32 in [0,1], differentiable
  at::Tensor vertices;      ///< [V,3] float32 stylized positions, differentiable
  at::Tensor faces;         ///< [F,3] int64
  Cameras cameras;          ///< the B cameras the images were rendered from
  RenderOptions render;     ///< options the images were rendered with
  std::optional<EdgeTopology> topology;  ///< edge topology of `faces` (built once per remesh)
  std::uint64_t seed = 0;   ///< for the guidance's own randomness (augmentations)
};

/// A differentiable loss of one render set; lower is better.
/// What a guidance's memory grows with.
struct GuidanceFootprint {
  std::int64_t elements_per_image = 0;  ///< activations kept per rendered image until the backward
  std::int64_t parameters = 0;          ///< weights the iteration works with (packed copies, their gradients' buffers)
};

class Guidance {
 public:
  virtual ~Guidance() = default;
  /// 0-dim float32 tensor, differentiable w.r.t. set.images / set.vertices.
  virtual at::Tensor loss(const RenderSet& set) = 0;
  /// One loss per set, each what loss(set) gives. CLIP overrides it to
  /// encode every set's images in one batch: one pass of larger matmuls
  /// instead of one per set (a step's three sets of 5 views: 15 images).
  /// Inline: Guidance keeps no key function, so code that links no guidance
  /// sources (the fuzzers' engine) still gets its vtable and typeinfo.
  virtual std::vector<at::Tensor> losses(const std::vector<RenderSet>& sets) {
    std::vector<at::Tensor> out;
    for (const RenderSet& set : sets) out.push_back(loss(set));
    return out;
  }
  /// How it reads in logs: "clip text 'a candle'".
  virtual std::string describe() const = 0;
  /// What its memory grows with, for the memory model (zeros: nothing of its own).
  virtual GuidanceFootprint footprint() const { return {}; }
};

/// Weighted sum of several guidances (several prompts, or prompt + target).
class CombinedGuidance : public Guidance {
 public:
  void add(double weight, std::unique_ptr<Guidance> guidance);
  bool empty() const { return parts_.empty(); }
  at::Tensor loss(const RenderSet& set) override;
  std::vector<at::Tensor> losses(const std::vector<RenderSet>& sets) override;
  std::string describe() const override;
  GuidanceFootprint footprint() const override;  ///< the parts' sum: each keeps its own graph

 private:
  std::vector<std::pair<double, std::unique_ptr<Guidance>>> parts_;
};

}  // namespace r3m
