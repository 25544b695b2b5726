#pragma once
/// Surface continuation: after a pass splits edges, each new base vertex
/// moves so that the stylized surface goes on where it was, instead of
/// wherever the (untrained) style field puts a point between two vertices.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>
#include <unordered_map>
#include <utility>

#include "r3m/mesh/mesh.h"
#include "r3m/remesh/remesh.h"

namespace r3m {

/// Base and stylized position of every vertex, by id (what a pass started from).
struct PositionsById {
  std::unordered_map<VertexId, std::pair<Vec3, Vec3>> of;
};

/// `stylized`: [n,3], rows in to_tensors order of `base`.
PositionsById positions_by_id(const Mesh& base, const at::Tensor& stylized);

/// The stylized surface at base positions ([k,3]) with their vertex
/// normals ([k,3]): the style field's M^S, which this module does not know.
using StylizeAt = std::function<at::Tensor(const at::Tensor& positions, const at::Tensor& normals)>;

/// Moves the vertices `report` split in so that `stylize_at` of each lands
/// on its parents' stylized midpoint plus the pass's offset (three
/// fixed-point steps); along a crease only along it, and off the base
/// surface only as far as its faces bend.
void continue_stylized_surface(Mesh& base, const RemeshReport& report, const PositionsById& before,
                               const StylizeAt& stylize_at);

}  // namespace r3m
