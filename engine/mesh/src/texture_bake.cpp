// Baking vertex colors into the atlas, and the textured outputs (OBJ + MTL +
// PNG, GLB).
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <ostream>
#include <unordered_map>

#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/texture_bake.h"
#include "texel_raster.h"

namespace r3m {

float linear_to_srgb(float linear) {
  const float c = std::fmin(1.f, std::fmax(0.f, linear));
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.f / 2.4f) - 0.055f;
}

float srgb_to_linear(float encoded) {
  const float c = std::fmin(1.f, std::fmax(0.f, encoded));
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

namespace {

std::vector<std::array<int, 3>> bake_face_rows(const TriMesh& tri) {
  std::vector<int> row(tri.n_vertices(), -1);
  int next = 0;
  for (auto v : tri.vertices()) row[v.idx()] = next++;
  std::vector<std::array<int, 3>> out;
  for (auto f : tri.faces()) {
    std::array<int, 3> face{};
    int k = 0;
    for (auto v : f.vertices()) face[k++] = row[v.idx()];
    out.push_back(face);
  }
  return out;
}

void check_atlas_matches(const UvAtlas& atlas, std::size_t n_faces) {
  if (!is_valid_texture_size(atlas.size) || atlas.corner_uv.size() != 3 * n_faces ||
      atlas.chart_of_face.size() != n_faces)
    throw InputError("the UV atlas does not belong to this mesh (" + std::to_string(atlas.chart_of_face.size()) +
                     " faces in the atlas, " + std::to_string(n_faces) + " in the mesh)");
}

// Fills `rings` rings of empty texels from their covered 8-neighbours (the
// mean of those), so bilinear lookups near a chart's edge read its own
// colors; the rest of the image gets the mean color (no dark bleeding into
// mipmaps).
void dilate_charts(Texture& texture, std::vector<std::uint8_t>& covered, int rings) {
  const int n = texture.size;
  std::vector<std::pair<std::size_t, std::array<std::uint8_t, 3>>> ring;
  for (int r = 0; r < rings; ++r) {
    ring.clear();
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        if (covered[static_cast<std::size_t>(y) * n + x]) continue;
        int sum[3] = {0, 0, 0}, count = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = x + dx, v = y + dy;
            if (u < 0 || v < 0 || u >= n || v >= n || !covered[static_cast<std::size_t>(v) * n + u]) continue;
            const std::uint8_t* c = &texture.rgb[3 * (static_cast<std::size_t>(v) * n + u)];
            sum[0] += c[0], sum[1] += c[1], sum[2] += c[2], ++count;
          }
        }
        if (count == 0) continue;
        ring.push_back({static_cast<std::size_t>(y) * n + x, {}});
        for (int k = 0; k < 3; ++k) ring.back().second[k] = static_cast<std::uint8_t>((sum[k] + count / 2) / count);
      }
    }
    for (const auto& [at, color] : ring) {
      covered[at] = 1;
      for (int k = 0; k < 3; ++k) texture.rgb[3 * at + k] = color[k];
    }
  }
  double mean[3] = {0, 0, 0};
  std::size_t count = 0;
  for (std::size_t i = 0; i < covered.size(); ++i) {
    if (!covered[i]) continue;
    for (int k = 0; k < 3; ++k) mean[k] += texture.rgb[3 * i + k];
    ++count;
  }
  for (std::size_t i = 0; i < covered.size() && count > 0; ++i) {
    if (covered[i]) continue;
    for (int k = 0; k < 3; ++k) texture.rgb[3 * i + k] = static_cast<std::uint8_t>(std::lround(mean[k] / count));
  }
}

// A face in texel coordinates with its corners' linear colors.
struct BakeFace {
  std::array<texel::Point, 3> at;
  std::array<Vec3, 3> color;
};

// The face's colors blended with `w` (extrapolated where a weight is
// negative), clamped to [0,1] and sRGB-encoded.
void store_color(Texture& texture, std::size_t at, const BakeFace& face, const std::array<double, 3>& w) {
  for (int k = 0; k < 3; ++k) {
    const double linear = w[0] * face.color[0][k] + w[1] * face.color[1][k] + w[2] * face.color[2][k];
    texture.rgb[3 * at + k] = static_cast<std::uint8_t>(std::lround(linear_to_srgb(static_cast<float>(linear)) * 255.f));
  }
}

// Texels within `reach` of a face that no face covers get the nearest face's
// colors, extrapolated linearly: a bilinear lookup inside a face near a chart's
// border then blends values of that face's own color ramp instead of a
// constant, exact for the linear blend the vertex colors define (but for the
// [0,1] clamp). Charts' triangles are 2 * padding texels apart and reach is at
// most 1.5 (a bilinear tap lies within 1 texel of the looked-up point per
// axis); with padding >= 2 no chart writes a texel that another one reads.
void extrapolate_borders(Texture& texture, std::vector<std::uint8_t>& covered, const std::vector<BakeFace>& faces,
                         double reach) {
  const int n = texture.size;
  std::vector<float> nearest(covered.size(), std::numeric_limits<float>::infinity());
  for (const BakeFace& face : faces) {
    double lo[2], hi[2];
    for (int d = 0; d < 2; ++d) {
      lo[d] = std::min({face.at[0][d], face.at[1][d], face.at[2][d]}) - reach;
      hi[d] = std::max({face.at[0][d], face.at[1][d], face.at[2][d]}) + reach;
    }
    for (int y = std::max(0, static_cast<int>(lo[1])); y <= std::min(n - 1, static_cast<int>(hi[1])); ++y) {
      for (int x = std::max(0, static_cast<int>(lo[0])); x <= std::min(n - 1, static_cast<int>(hi[0])); ++x) {
        const std::size_t at = static_cast<std::size_t>(y) * n + x;
        if (covered[at]) continue;
        const double px = x + 0.5, py = y + 0.5;
        const double distance = texel::distance_to_triangle(face.at[0], face.at[1], face.at[2], px, py);
        if (distance > reach || distance >= nearest[at]) continue;
        nearest[at] = static_cast<float>(distance);
        store_color(texture, at, face, texel::barycentric(face.at[0], face.at[1], face.at[2], px, py));
      }
    }
  }
  for (std::size_t at = 0; at < covered.size(); ++at) covered[at] = covered[at] || std::isfinite(nearest[at]);
}

void append_png_bytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
}

// One output vertex per (mesh vertex, chart): the UV seams split vertices.
struct UvWedges {
  std::vector<int> vertex;                   // mesh row of each wedge
  std::vector<std::array<float, 2>> uv;      // its (u,v)
  std::vector<std::array<int, 3>> faces;     // wedge rows per face
};

UvWedges wedges_of(const std::vector<std::array<int, 3>>& faces, const UvAtlas& atlas) {
  UvWedges out;
  std::unordered_map<std::uint64_t, int> index;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    std::array<int, 3> face{};
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t key = (static_cast<std::uint64_t>(faces[f][k]) << 32) |
                                static_cast<std::uint32_t>(atlas.chart_of_face[f]);
      const auto [it, added] = index.emplace(key, static_cast<int>(out.vertex.size()));
      if (added) out.vertex.push_back(faces[f][k]), out.uv.push_back(atlas.corner_uv[3 * f + k]);
      face[k] = it->second;
    }
    out.faces.push_back(face);
  }
  return out;
}

void write_textured_obj(const GlbMesh& rows, const UvWedges& wedges, std::ostream& out) {
  out << "# written by textr3mesh\nmtllib mesh.mtl\n";
  char line[160];
  for (const Vec3& p : rows.positions) out.write(line, std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]));
  // OBJ's v runs up from the image's bottom row; ours from the top.
  for (const auto& uv : wedges.uv) out.write(line, std::snprintf(line, sizeof line, "vt %.9g %.9g\n", uv[0], 1.0 - uv[1]));
  for (const Vec3& n : rows.normals) out.write(line, std::snprintf(line, sizeof line, "vn %.6g %.6g %.6g\n", n[0], n[1], n[2]));
  out << "usemtl textr3mesh\n";
  for (std::size_t f = 0; f < rows.faces.size(); ++f) {
    const auto& v = rows.faces[f];
    const auto& t = wedges.faces[f];
    out.write(line, std::snprintf(line, sizeof line, "f %d/%d/%d %d/%d/%d %d/%d/%d\n", v[0] + 1, t[0] + 1, v[0] + 1,
                                  v[1] + 1, t[1] + 1, v[1] + 1, v[2] + 1, t[2] + 1, v[2] + 1));
  }
}

constexpr const char* kTexturedMtl =
    "# written by textr3mesh\nnewmtl textr3mesh\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd mesh.png\n";

}  // namespace

Texture bake_vertex_colors(const Mesh& mesh, const UvAtlas& atlas, int dilation) {
  if (!mesh.has_colors()) throw InputError("cannot bake a texture: the mesh has no vertex colors");
  const auto faces = bake_face_rows(mesh.tri());
  check_atlas_matches(atlas, faces.size());
  std::vector<BakeFace> placed;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    BakeFace face;
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 2; ++d) face.at[k][d] = static_cast<double>(atlas.corner_uv[3 * f + k][d]) * atlas.size;
      face.color[k] = mesh.tri().color(OpenMesh::VertexHandle(faces[f][k]));
    }
    placed.push_back(face);
  }
  Texture texture;
  texture.size = atlas.size;
  const std::size_t texels = static_cast<std::size_t>(atlas.size) * atlas.size;
  texture.rgb.assign(3 * texels, 0);
  std::vector<std::uint8_t> covered(texels, 0);
  for (const BakeFace& face : placed) {
    texel::rasterize_triangle(face.at[0], face.at[1], face.at[2], atlas.size, atlas.size,
                              [&](int x, int y, double wa, double wb, double wc) {
                                const std::size_t at = static_cast<std::size_t>(y) * atlas.size + x;
                                covered[at] = 1;
                                store_color(texture, at, face, {wa, wb, wc});
                              });
  }
  extrapolate_borders(texture, covered, placed, std::min(1.5, static_cast<double>(dilation)));
  dilate_charts(texture, covered, dilation);
  return texture;
}

std::string encode_png(const Texture& texture) {
  std::string png;
  if (!stbi_write_png_to_func(append_png_bytes, &png, texture.size, texture.size, 3, texture.rgb.data(), 3 * texture.size))
    throw FileAccessError("could not encode the baked texture as PNG");
  return png;
}

GlbMesh textured_glb_mesh(const Mesh& mesh, const UvAtlas& atlas, std::string png) {
  const GlbMesh rows = glb_mesh(mesh);
  check_atlas_matches(atlas, rows.faces.size());
  const UvWedges wedges = wedges_of(rows.faces, atlas);
  GlbMesh out;
  for (int v : wedges.vertex) out.positions.push_back(rows.positions[v]), out.normals.push_back(rows.normals[v]);
  out.uvs = wedges.uv;
  out.faces = wedges.faces;
  out.base_color_png = std::move(png);
  return out;
}

UvAtlas save_textured_mesh(const Mesh& mesh, const std::filesystem::path& folder, const AtlasOptions& options) {
  const UvAtlas atlas = build_uv_atlas(mesh, options);
  std::string png = encode_png(bake_vertex_colors(mesh, atlas, options.padding));
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw FileAccessError("cannot create the texture folder '" + folder.string() + "': " + ec.message());
  const GlbMesh rows = glb_mesh(mesh);
  const UvWedges wedges = wedges_of(rows.faces, atlas);
  write_file_atomically(folder / "mesh.png", png);
  write_file_atomically(folder / "mesh.mtl", kTexturedMtl);
  write_file_atomically(folder / "mesh.obj", [&](std::ostream& out) { write_textured_obj(rows, wedges, out); });
  const GlbMesh textured = textured_glb_mesh(mesh, atlas, std::move(png));
  write_file_atomically(folder / "mesh.glb", [&](std::ostream& out) { write_glb(textured, out); });
  return atlas;
}

}  // namespace r3m
