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

/// The remeshing protocol's unevenly tessellated input: `mesh` decimated to
/// `uniform_vertices`, then only its half x >= the box centre decimated
/// further (the other half's vertices locked) until `final_vertices` remain,
/// so one half is dense and the other coarse. Throws InputError as decimate
/// does, and when final_vertices > uniform_vertices.
Mesh decimate_unevenly(const Mesh& mesh, std::size_t uniform_vertices, std::size_t final_vertices);

/// Whether a point lies on the detailed part of the protocol meshes below
/// (x > 0): the half of the bumpy sphere that carries the bumps.
inline bool on_detailed_half(const Vec3& p) { return p[0] > 0.f; }

/// The developing-detail target: an icosphere of `level` (radius 0.5) whose
/// half x > 0 carries `bumps` round bumps of `height` (fraction of the
/// radius) and angular radius `width` (radians), centred on a Fibonacci
/// spiral over that half. The other half is the plain sphere. Throws
/// ConfigError for a level outside [0, 8] or a non-positive width.
Mesh bumpy_sphere(int level, int bumps = 40, float height = 0.08f, float width = 0.12f);

/// The share of `result`'s vertices whose id `start` does not have (added
/// since, and still there) that lie on the detailed half, x > `from_x` (0:
/// on_detailed_half of the bumpy sphere; the box centre: the uneven input's
/// coarse half): 0 when none were added. By id, so vertices that replace
/// collapsed ones at a full budget count too.
double added_share_on_detailed_half(const Mesh& start, const Mesh& result, float from_x = 0.f);

/// Uniform linear 1:4 subdivision: a new vertex at every edge midpoint, each
/// face split into four. The surface is unchanged; V grows to V + E.
Mesh subdivide_midpoint(const Mesh& mesh);

}  // namespace r3m
