#pragma once
// Merging a triangle soup's corners into shared vertices by exact
// coordinates, as STL needs (it stores every corner separately).
#include <cstdint>
#include <vector>

#include "r3m/mesh/mesh.h"

namespace r3m::mesh_io {

struct MergedCorners {
  std::vector<Vec3> positions;        ///< one per distinct point, in order of first appearance
  std::vector<std::int64_t> indices;  ///< one per corner, into positions
};

/// Corners with bit-identical coordinates become one vertex; -0 and 0 are
/// the same point. Linear time, and cache-friendly at any size: corners are
/// bucketed by hash (and the results by corner number) in streaming passes,
/// so no lookup touches a table larger than the L2 cache.
MergedCorners merge_corners(const std::vector<Vec3>& corners);

}  // namespace r3m::mesh_io
