#pragma once
/// Topological and geometric statistics of a mesh (what `textr3mesh-cli info` prints).
#include <cstddef>

#include "r3m/mesh/mesh.h"
#include "r3m/mesh/normalize.h"

namespace r3m {

struct EdgeLengthStats {
  double min = 0, median = 0, max = 0;
};

struct MeshStats {
  std::size_t vertices = 0, faces = 0, edges = 0;
  std::size_t components = 0;      ///< connected through edges
  std::size_t boundary_loops = 0;  ///< closed chains of boundary edges
  long euler = 0;                  ///< V - E + F
  long genus = 0;                  ///< (2 C - chi - B) / 2, summed over components
  bool manifold = true;            ///< every vertex has a single fan of faces
  BoundingBox bbox;                ///< in input coordinates
  EdgeLengthStats edge_length;     ///< after normalization to the unit box
};

MeshStats compute_stats(const Mesh& mesh);

/// Number of connected components (vertices linked by edges).
std::size_t count_components(const TriMesh& tri);

/// Number of boundary loops.
std::size_t count_boundary_loops(const TriMesh& tri);

}  // namespace r3m
