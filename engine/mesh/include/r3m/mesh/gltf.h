#pragma once
/// glTF 2.0 binary (.glb) output: one mesh, one node, one material, every
/// array in the one BIN chunk (docs/mesh.md, "glTF").
#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "r3m/mesh/mesh.h"

namespace r3m {

/// A triangle mesh as glTF stores it: flat arrays, one row per glTF vertex.
struct GlbMesh {
  std::vector<Vec3> positions;                ///< [n] float32
  std::vector<Vec3> normals;                  ///< [n] unit length (or empty: no NORMAL)
  std::vector<Vec3> colors;                   ///< [n] COLOR_0, linear RGB in [0,1] (or empty)
  std::vector<std::array<float, 2>> uvs;      ///< [n] TEXCOORD_0, (0,0) = top left of the image (or empty)
  std::vector<std::array<int, 3>> faces;      ///< [m] rows of the arrays above, counter-clockwise
  std::string base_color_png;                 ///< baseColorTexture as PNG bytes, sRGB-encoded (needs uvs)
};

/// `mesh` as glTF arrays, rows in handle order (the PLY's and OBJ's order):
/// positions, area-weighted vertex normals from the faces, and its colors as
/// stored (our colors are linear RGB, as COLOR_0 is) when it has colors.
GlbMesh glb_mesh(const Mesh& mesh);

/// Writes `mesh` as a .glb to `out`. Throws InputError on inconsistent
/// array sizes, a face index out of range, or uvs without a texture (or the reverse).
void write_glb(const GlbMesh& mesh, std::ostream& out);

}  // namespace r3m
