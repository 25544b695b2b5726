#include "r3m/guidance/target_guidance.h"

#include <ATen/ATen.h>

#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"

namespace r3m {

TargetMeshGuidance::TargetMeshGuidance(const Mesh& target, std::string name) : name_(std::move(name)) {
  Mesh normalized = target;
  normalize(normalized);
  const MeshTensors t = to_tensors(normalized);
  vertices_ = t.vertices;
  faces_ = t.faces;
  topology_ = build_edge_topology(faces_, vertices_.size(0));
}

at::Tensor TargetMeshGuidance::loss(const RenderSet& set) {
  RenderOptions shaded = set.render;
  shaded.mode = RenderMode::Shaded;
  RenderOptions normals = set.render;
  normals.mode = RenderMode::Normals;
  at::Tensor target_shaded, target_normals;
  {
    at::NoGradGuard no_grad;  // the target is fixed
    target_shaded = render(vertices_, faces_, at::Tensor(), set.cameras, shaded, topology_).image;
    target_normals = render(vertices_, faces_, at::Tensor(), set.cameras, normals, topology_).image;
  }
  const at::Tensor own_normals =
      render(set.vertices, set.faces, at::Tensor(), set.cameras, normals, set.topology).image;
  return (set.images - target_shaded).abs().mean() + (own_normals - target_normals).abs().mean();
}

double chamfer_distance(const at::Tensor& a, const at::Tensor& b) {
  at::NoGradGuard no_grad;
  auto one_way = [](const at::Tensor& from, const at::Tensor& to) {
    double sum = 0;
    for (int64_t start = 0; start < from.size(0); start += 2048) {
      const at::Tensor chunk = from.slice(0, start, std::min(start + 2048, from.size(0)));
      sum += at::cdist(chunk, to).pow(2).amin(1).sum().item<double>();
    }
    return sum / static_cast<double>(from.size(0));
  };
  return one_way(a, b) + one_way(b, a);
}

}  // namespace r3m
