#pragma once
/// Target-mesh guidance: render a target mesh from the same cameras and take
/// the L1 distance of shaded and normal images (inverse rendering, no CLIP).
/// It makes the whole pipeline measurable without real CLIP weights.
#include <ATen/core/Tensor.h>

#include <string>

#include "r3m/guidance/guidance.h"
#include "r3m/mesh/mesh.h"

namespace r3m {

class TargetMeshGuidance : public Guidance {
 public:
  /// `target` is normalized to the unit box here, like the source mesh;
  /// `name` (its file name, say) goes into describe(), so logs say which.
  explicit TargetMeshGuidance(const Mesh& target, std::string name = "");

  at::Tensor loss(const RenderSet& set) override;
  std::string describe() const override { return name_.empty() ? "target mesh" : "target mesh " + name_; }

 private:
  at::Tensor vertices_;  // [V,3] float32, unit box
  at::Tensor faces_;     // [F,3] int64
  EdgeTopology topology_;  // of faces_, for silhouette antialiasing
  std::string name_;
};

/// Symmetric Chamfer distance between two point sets [N,3] and [M,3]
/// (mean squared nearest-neighbour distance both ways), computed in chunks.
double chamfer_distance(const at::Tensor& a, const at::Tensor& b);

}  // namespace r3m
