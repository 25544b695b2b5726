#pragma once
/// Turning untrusted polygon data into a valid Mesh. Fatal problems throw a
/// typed InputError; fixable ones are repaired and reported.
///
/// Repair policy (docs/mesh.md): polygons are fan-triangulated; degenerate and
/// duplicate faces and unreferenced vertices are dropped; inconsistently
/// oriented faces are flipped to agree with the majority of their component;
/// faces beyond the second on a non-manifold edge, and faces of a
/// non-orientable patch, are detached onto their own vertex copies;
/// non-manifold ("bowtie") vertices are split, one copy per fan. Every repair
/// is counted and described in ValidationReport::warnings.
#include <cstdint>
#include <string>
#include <vector>

#include "r3m/mesh/mesh.h"

namespace r3m {

/// Raw mesh data as read from a file, before any validation.
struct MeshSoup {
  std::vector<Vec3> positions;
  std::vector<Vec3> colors;                  ///< empty, or one per position
  std::vector<std::int64_t> indices;         ///< polygon corners, 0-based, concatenated
  std::vector<std::uint32_t> polygon_sizes;  ///< corners per polygon
  std::vector<std::string> warnings;         ///< what the reader accepted but the file did not say exactly
};

/// What validation found and repaired.
struct ValidationReport {
  std::size_t polygons_triangulated = 0;  ///< faces with more than 3 corners
  std::size_t degenerate_faces = 0;       ///< dropped: repeated corner or zero area
  std::size_t duplicate_faces = 0;        ///< dropped: same corners as an earlier face
  std::size_t unreferenced_vertices = 0;  ///< dropped: used by no face
  std::size_t nonmanifold_edges = 0;      ///< edges with more than two faces
  std::size_t nonmanifold_vertices = 0;   ///< bowtie vertices, split into one copy per fan
  std::size_t reoriented_faces = 0;       ///< flipped to agree with their neighbours
  std::size_t detached_faces = 0;         ///< moved onto their own vertices
  std::vector<std::string> warnings;      ///< one sentence per finding

  /// True when the input needed no topological repair.
  bool input_manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0; }
};

struct BuiltMesh {
  Mesh mesh;
  ValidationReport report;
};

/// Validates and repairs `soup` into a Mesh. `source` names the input in
/// messages (a path). Throws EmptyMeshError (no vertices or no faces),
/// NonFiniteError, IndexRangeError.
BuiltMesh build_mesh(const MeshSoup& soup, const std::string& source);

}  // namespace r3m
