#pragma once
/// Meshes generated in code (closed, manifold, outward-facing triangles).
#include "r3m/mesh/mesh.h"

namespace r3m {

/// Axis-aligned cube of side `size` centered at the origin: 8 vertices, 12 faces.
Mesh make_cube(float size = 1.f);

/// Subdivided icosahedron on a sphere of `radius`: 10 * 4^level + 2 vertices.
/// Throws ConfigError for level outside [0, 8].
Mesh make_icosphere(int level, float radius = 0.5f);

/// Capped cylinder along +y centered at the origin, `segments` around (>= 3),
/// `rings` height subdivisions (>= 1). Throws ConfigError when out of range.
Mesh make_cylinder(int segments = 32, int rings = 8, float radius = 0.25f, float height = 1.f);

}  // namespace r3m
