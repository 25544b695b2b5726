#pragma once
/// Resolution changes for the remeshing ablation: quadric decimation to a
/// vertex count (the "coarse input" of the protocol) and the uniform 1:4
/// subdivision it is compared against.
#include <cstddef>

#include "r3m/mesh/mesh.h"

namespace r3m {

/// A copy of `mesh` reduced to at most `target_vertices` vertices by quadric
/// error decimation (OpenMesh Decimater + ModQuadric), garbage-collected,
/// colors dropped, ids renumbered in row order. A mesh already at or below
/// the target is returned as is. Throws InputError when the target is below 4
/// or the mesh has no faces; the result may keep more vertices than asked
/// when no further collapse is legal (it says so in the count).
Mesh decimate(const Mesh& mesh, std::size_t target_vertices);

/// Uniform linear 1:4 subdivision: a new vertex at every edge midpoint, each
/// face split into four. The surface is unchanged; V grows to V + E.
Mesh subdivide_midpoint(const Mesh& mesh);

}  // namespace r3m
