#pragma once
// Meshes and measurements shared by the remesh tests and benchmark.
#include <ATen/core/Tensor.h>

#include <map>
#include <string>
#include <vector>

#include "r3m/mesh/mesh.h"

namespace r3m::test {

/// Row-order positions of `mesh` ([n,3] float32), i.e. a static M^S = M.
at::Tensor positions_of(const Mesh& mesh);

/// Planar n x n grid of unit squares on z = 0 (each split along one diagonal,
/// or alternating diagonals when `union_jack`), spanning [0, n]^2. Open mesh.
Mesh make_grid(int n, bool union_jack = false);

/// `mesh`'s positions pushed along the radial direction by `amplitude` times a
/// high-frequency pattern, on vertices with y > `cap_y` only: a local "style".
at::Tensor bumpy_positions(const Mesh& mesh, float amplitude, float cap_y);

/// Position of every vertex by id.
std::map<VertexId, Vec3> points_by_id(const Mesh& mesh);

/// Unit normals of the faces around each vertex, by id.
std::map<VertexId, std::vector<OpenMesh::Vec3d>> face_normals_around_by_id(const Mesh& mesh);

/// Smallest face area.
double min_face_area(const Mesh& mesh);

}  // namespace r3m::test
