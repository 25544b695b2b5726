#pragma once
// Internal helpers shared by the remesh module's sources (not installed).
#include <ATen/core/Tensor.h>

#include <string>
#include <vector>

#include "r3m/mesh/mesh.h"

namespace r3m::remesh_detail {

/// A point in double precision, where the module's geometry is computed.
inline OpenMesh::Vec3d to_d(const Vec3& p) { return OpenMesh::Vec3d(p[0], p[1], p[2]); }

/// Live vertex handles in handle order: row i of to_tensors is handles[i].
std::vector<TriMesh::VertexHandle> live_vertices(const TriMesh& tri);

/// "[3,4] Float" for messages.
std::string shape_of(const at::Tensor& t);

/// Reads `positions` ([n,3] float32, n = live vertices) into one point per
/// vertex handle index (deleted handles get zeros). `what` names the tensor
/// in messages. Throws InputError / NonFiniteError.
std::vector<Vec3> positions_by_handle(const TriMesh& tri, const at::Tensor& positions, const char* what);

/// Throws NonFiniteError when a live vertex of `tri` has a NaN/inf coordinate.
void require_finite_points(const TriMesh& tri, const char* what);

}  // namespace r3m::remesh_detail
