#pragma once
/// Texture baking (docs/mesh.md, "Textures"): a UV atlas for a mesh — charts
/// grown by normal cone, each projected on the plane of its seed face, packed
/// on shelves with padding — and the per-vertex colors rasterized into the
/// atlas image, the padding around each chart filled from its edge faces
/// (extrapolated, then dilated).
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "r3m/mesh/gltf.h"
#include "r3m/mesh/mesh.h"

namespace r3m {

/// UV atlas parameters.
struct AtlasOptions {
  int size = 1024;            ///< texture width = height in texels: a power of two in [16, 8192]
  double cone_degrees = 45.0;  ///< faces of a chart are within this angle of its seed's normal (area stretch <= 1/cos)
  int padding = 2;            ///< free texels around each chart, filled by dilation (bilinear lookups need >= 1)
};

/// Whether `size` is a valid texture size (a power of two in [16, 8192]).
bool is_valid_texture_size(std::int64_t size);

/// One UV per face corner; faces and vertices in handle order (rows of the
/// mesh's OBJ/PLY).
struct UvAtlas {
  int size = 0;                                ///< texels per side
  int charts = 0;                              ///< number of charts
  std::vector<int> chart_of_face;              ///< [F] chart index of each face
  std::vector<std::array<float, 2>> corner_uv;  ///< [3F] (u,v) in [0,1], (0,0) = top left texel corner
  double max_area_stretch = 1.0;               ///< largest 3D area / UV area ratio over faces, relative to the atlas mean
};

/// Builds the atlas. Throws ConfigError on an invalid size, InputError when
/// the mesh has no faces or its charts do not fit (the message names the
/// smallest size worth trying).
UvAtlas build_uv_atlas(const Mesh& mesh, const AtlasOptions& options = {});

/// An 8-bit RGB image, row 0 at the top.
struct Texture {
  int size = 0;
  std::vector<std::uint8_t> rgb;  ///< [size*size*3], sRGB-encoded
};

/// Rasterizes the mesh's vertex colors (linear RGB) into the atlas (each texel
/// whose center a face covers gets the barycentric blend of its corners'
/// colors, sRGB-encoded); texels within min(1.5, dilation) of a face get its
/// blend extrapolated, so bilinear lookups at chart borders stay on the face's
/// color ramp; the rest of `dilation` rings around the charts is filled from
/// covered neighbours, and the unused image with the mean color. Throws
/// InputError when the mesh has no colors or does not match the atlas.
Texture bake_vertex_colors(const Mesh& mesh, const UvAtlas& atlas, int dilation);

/// The textured mesh as glTF arrays: one vertex per (mesh vertex, chart),
/// smooth normals of the mesh, no COLOR_0, `png` as the base color texture.
GlbMesh textured_glb_mesh(const Mesh& mesh, const UvAtlas& atlas, std::string png);

/// Encodes a texture as PNG bytes. Throws FileAccessError if encoding fails.
std::string encode_png(const Texture& texture);

/// Builds the atlas, bakes it and writes `folder`/mesh.obj (v, vt, vn, with
/// `mtllib mesh.mtl`), mesh.mtl (map_Kd mesh.png), mesh.png and mesh.glb,
/// each atomically; creates `folder`. Throws as build_uv_atlas and
/// bake_vertex_colors do, FileAccessError when the folder cannot be written.
UvAtlas save_textured_mesh(const Mesh& mesh, const std::filesystem::path& folder, const AtlasOptions& options = {});

/// sRGB transfer functions (IEC 61966-2-1) on [0,1].
float linear_to_srgb(float linear);
float srgb_to_linear(float encoded);

}  // namespace r3m
