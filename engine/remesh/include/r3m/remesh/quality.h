#pragma once
/// Mesh quality measures used by the remesher, its tests and the CLI report.
#include "r3m/mesh/mesh.h"

namespace r3m {

/// Degree error of a vertex (Eq. 17): valence - 4 on the boundary, valence - 6 inside.
int valence_error(const TriMesh& tri, TriMesh::VertexHandle v);

/// Phi_omega of Eq. 16: sum over live vertices of valence_error^2.
long valence_energy(const TriMesh& tri);

/// Smallest interior angle of any live face, in degrees (0 for a degenerate
/// face, 180 when the mesh has no faces).
double min_angle_degrees(const TriMesh& tri);

/// Sum of the live faces' areas.
double surface_area(const TriMesh& tri);

}  // namespace r3m
