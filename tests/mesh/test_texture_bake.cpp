// Texture baking: the atlas (charts that never share a texel, padding between
// them, bounded stretch), the baked colors against the vertex colors (texture
// lookups at barycentric points, and renders of the two .glb files from the
// same cameras), the textured OBJ/MTL/PNG, and bad input.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/texture_bake.h"
#include "r3m/render/camera.h"
#include "r3m/render/rasterize.h"
#include "../common/temp_dir.h"
#include "glb_reader.h"

namespace r3m {
namespace {

using testing::TempDir;

// Smooth colors with a few periods over the mesh, linear RGB in [0.01, 0.99].
Mesh with_smooth_colors(Mesh mesh) {
  for (auto v : mesh.tri().vertices()) {
    const Vec3 p = mesh.tri().point(v);
    mesh.tri().set_color(v, Vec3(0.5f + 0.49f * std::sin(6.1f * p[0] + 0.3f), 0.5f + 0.49f * std::cos(4.7f * p[1]),
                                 0.5f + 0.49f * std::sin(5.3f * p[2] + 1.f)));
  }
  mesh.set_has_colors(true);
  return mesh;
}

Mesh shared_mesh(const char* name) {
  return with_smooth_colors(load_mesh(std::filesystem::path(R3M_SHARED_DATA) / "meshes" / name).mesh);
}

struct Corners {
  std::vector<std::array<int, 3>> faces;  // vertex rows, handle order
  std::vector<Vec3> colors;
};

Corners corners_of(const Mesh& mesh) {
  Corners out;
  for (auto v : mesh.tri().vertices()) out.colors.push_back(mesh.tri().color(v));
  for (auto f : mesh.tri().faces()) {
    std::array<int, 3> face{};
    int k = 0;
    for (auto v : f.vertices()) face[k++] = v.idx();
    out.faces.push_back(face);
  }
  return out;
}

// The test's own coverage rule, independent of the baker's: a texel belongs to
// a triangle when its center is strictly inside (centers exactly on an edge
// count for neither, so shared edges cannot produce false overlaps).
template <typename Visit>
void strictly_inside_texels(const std::array<float, 2>* uv, int size, Visit&& visit) {
  double p[3][2];
  for (int k = 0; k < 3; ++k) p[k][0] = uv[k][0] * double(size), p[k][1] = uv[k][1] * double(size);
  auto cross = [&](int a, int b, double x, double y) {
    return (p[b][0] - p[a][0]) * (y - p[a][1]) - (p[b][1] - p[a][1]) * (x - p[a][0]);
  };
  const double area = cross(0, 1, p[2][0], p[2][1]);
  if (area == 0) return;
  const double lo_x = std::min({p[0][0], p[1][0], p[2][0]}), hi_x = std::max({p[0][0], p[1][0], p[2][0]});
  const double lo_y = std::min({p[0][1], p[1][1], p[2][1]}), hi_y = std::max({p[0][1], p[1][1], p[2][1]});
  for (int y = std::max(0, int(lo_y) - 1); y <= std::min(size - 1, int(hi_y) + 1); ++y) {
    for (int x = std::max(0, int(lo_x) - 1); x <= std::min(size - 1, int(hi_x) + 1); ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      const double a = cross(1, 2, cx, cy) * area, b = cross(2, 0, cx, cy) * area, c = cross(0, 1, cx, cy) * area;
      if (a > 0 && b > 0 && c > 0) visit(x, y);
    }
  }
}

// Which face (-1: none) owns each texel; fails the test where two do.
std::vector<int> texel_owners(const UvAtlas& atlas) {
  std::vector<int> owner(static_cast<std::size_t>(atlas.size) * atlas.size, -1);
  std::size_t doubles = 0;
  for (std::size_t f = 0; f < atlas.chart_of_face.size(); ++f) {
    strictly_inside_texels(&atlas.corner_uv[3 * f], atlas.size, [&](int x, int y) {
      int& o = owner[static_cast<std::size_t>(y) * atlas.size + x];
      doubles += o >= 0;
      o = static_cast<int>(f);
    });
  }
  EXPECT_EQ(doubles, 0u) << "texels covered by two triangles";
  return owner;
}

void expect_sound_atlas(const Mesh& mesh, const AtlasOptions& options) {
  const UvAtlas atlas = build_uv_atlas(mesh, options);
  ASSERT_EQ(atlas.chart_of_face.size(), mesh.n_faces());
  for (const auto& uv : atlas.corner_uv) {
    ASSERT_TRUE(uv[0] >= 0 && uv[0] <= 1 && uv[1] >= 0 && uv[1] <= 1);
  }
  const std::vector<int> owner = texel_owners(atlas);
  // Padding: a texel of one chart has no texel of another within 2 * padding
  // (each chart's rectangle keeps `padding` free texels on every side).
  const int n = atlas.size, reach = 2 * options.padding;
  std::size_t close = 0, used = 0;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const int f = owner[static_cast<std::size_t>(y) * n + x];
      if (f < 0) continue;
      ++used;
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dx = -reach; dx <= reach; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= n || v >= n) continue;
          const int g = owner[static_cast<std::size_t>(v) * n + u];
          close += g >= 0 && atlas.chart_of_face[g] != atlas.chart_of_face[f];
        }
      }
    }
  }
  EXPECT_EQ(close, 0u) << "texels of different charts closer than the padding allows";
  EXPECT_GT(used, std::size_t(n) * n / 5) << "the packing leaves most of the image unused";
  // Projection on the seed's plane within the normal cone: 3D area / UV area
  // (relative to the mean) is at most 1 / cos(cone).
  EXPECT_LE(atlas.max_area_stretch, 1.0 / std::cos(options.cone_degrees * M_PI / 180.0) + 1e-3);
  std::printf("[atlas] %zu faces, %d charts, %.1f%% of texels used, max area stretch %.3f\n", mesh.n_faces(),
              atlas.charts, 100.0 * used / (double(n) * n), atlas.max_area_stretch);
}

TEST(UvAtlas, CubeHasOneChartPerSideWithoutStretch) {
  const Mesh cube = make_cube();
  const UvAtlas atlas = build_uv_atlas(cube, AtlasOptions{64});
  EXPECT_EQ(atlas.charts, 6);
  EXPECT_NEAR(atlas.max_area_stretch, 1.0, 1e-3);
  texel_owners(atlas);
}

TEST(UvAtlas, ChartsNeverShareATexelAndKeepThePadding) {
  expect_sound_atlas(make_icosphere(4), AtlasOptions{512});
  expect_sound_atlas(shared_mesh("candle.obj"), AtlasOptions{1024});
  expect_sound_atlas(shared_mesh("teapot.obj"), AtlasOptions{1024, 30.0, 3});
}

TEST(UvAtlas, BadSizesAndOptionsAreConfigErrors) {
  const Mesh mesh = make_icosphere(1);
  for (int size : {0, 8, 1000, 16384, -1024}) {
    EXPECT_THROW(build_uv_atlas(mesh, AtlasOptions{size}), ConfigError) << size;
    EXPECT_FALSE(is_valid_texture_size(size)) << size;
  }
  for (int size : {16, 1024, 8192}) EXPECT_TRUE(is_valid_texture_size(size)) << size;
  EXPECT_THROW(build_uv_atlas(mesh, AtlasOptions{64, 90.0, 2}), ConfigError);
  EXPECT_THROW(build_uv_atlas(mesh, AtlasOptions{64, 45.0, 0}), ConfigError);
}

TEST(UvAtlas, TooManyChartsForTheSizeSaysWhichSizeFits) {
  const Mesh sphere = make_icosphere(4);  // 5120 faces, hundreds of charts
  try {
    build_uv_atlas(sphere, AtlasOptions{16});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("use a size of at least"), std::string::npos) << e.what();
  }
}

// Bilinear lookup with clamp-to-edge, as glTF's LINEAR sampler: texels are
// decoded from sRGB first, as a GPU's sRGB texture fetch does.
Vec3 sample_linear(const std::uint8_t* pixels, int size, int channels, float u, float v) {
  const double x = u * double(size) - 0.5, y = v * double(size) - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  Vec3 out(0, 0, 0);
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      const int tx = std::clamp(x0 + i, 0, size - 1), ty = std::clamp(y0 + j, 0, size - 1);
      const double w = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);
      const std::uint8_t* c = pixels + channels * (static_cast<std::size_t>(ty) * size + tx);
      for (int k = 0; k < 3; ++k) out[k] += static_cast<float>(w * srgb_to_linear(c[k] / 255.f));
    }
  }
  return out;
}

// Stated tolerance (linear RGB, per channel, over every sample): mean 0.003,
// worst 0.02. The bake is exact at texel centers but for the 8-bit sRGB
// rounding (< 0.004 in linear terms); between centers the bilinear lookup
// departs from the barycentric blend by the colors' curvature over a texel;
// at chart borders it reads extrapolated texels of the same face's ramp.
// Measured: lookups mean 0.0011 / worst 0.0044 (candle, 1024), renders mean
// 0.0010 / worst 0.011 (teapot, 1024, 6 views of 256). Without the border
// extrapolation (plain averaging dilation) the worst lookup was 0.15.
constexpr double kMeanTolerance = 0.003;
constexpr double kWorstTolerance = 0.02;

TEST(TextureBake, TextureLookupsAtBarycentricPointsMatchTheVertexColors) {
  const Mesh mesh = shared_mesh("candle.obj");
  const UvAtlas atlas = build_uv_atlas(mesh, AtlasOptions{1024});
  const Texture texture = bake_vertex_colors(mesh, atlas, 2);
  ASSERT_EQ(texture.rgb.size(), 3u * 1024 * 1024);
  const Corners corners = corners_of(mesh);
  // Corners pulled 2% inward, edge midpoints, the centroid: seams included.
  const std::vector<std::array<double, 3>> points = {
      {0.98, 0.01, 0.01}, {0.01, 0.98, 0.01}, {0.01, 0.01, 0.98}, {0.5, 0.5, 0}, {0, 0.5, 0.5},
      {0.5, 0, 0.5},      {1 / 3., 1 / 3., 1 / 3.}};
  double sum = 0, worst = 0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < corners.faces.size(); ++f) {
    const auto* uv = &atlas.corner_uv[3 * f];
    for (const auto& w : points) {
      const float u = static_cast<float>(w[0] * uv[0][0] + w[1] * uv[1][0] + w[2] * uv[2][0]);
      const float v = static_cast<float>(w[0] * uv[0][1] + w[1] * uv[1][1] + w[2] * uv[2][1]);
      const Vec3 got = sample_linear(texture.rgb.data(), texture.size, 3, u, v);
      for (int k = 0; k < 3; ++k) {
        const double want = w[0] * corners.colors[corners.faces[f][0]][k] +
                            w[1] * corners.colors[corners.faces[f][1]][k] +
                            w[2] * corners.colors[corners.faces[f][2]][k];
        const double error = std::fabs(got[k] - want);
        sum += error, worst = std::max(worst, error), ++count;
      }
    }
  }
  std::printf("[bake] lookups vs vertex colors: mean %.5f, worst %.5f\n", sum / count, worst);
  EXPECT_LT(sum / count, kMeanTolerance);
  EXPECT_LT(worst, kWorstTolerance);
}

// A .glb read back with tinygltf: positions, faces and per-vertex values.
struct LoadedGlb {
  tinygltf::Model model;
  std::vector<float> positions, colors, uvs;
  std::vector<std::int64_t> faces;
};

std::vector<float> floats_of(const tinygltf::Model& model, int accessor_index, int width) {
  const auto& accessor = model.accessors[accessor_index];
  const auto& view = model.bufferViews[accessor.bufferView];
  const auto* rows = reinterpret_cast<const float*>(model.buffers[view.buffer].data.data() + view.byteOffset +
                                                    accessor.byteOffset);
  return {rows, rows + accessor.count * width};
}

LoadedGlb load_glb(const std::filesystem::path& path) {
  LoadedGlb out;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&out.model, &error, &warning, path.string())) << error;
  EXPECT_TRUE(warning.empty()) << warning;
  const auto& primitive = out.model.meshes.at(0).primitives.at(0);
  out.positions = floats_of(out.model, primitive.attributes.at("POSITION"), 3);
  if (primitive.attributes.count("COLOR_0")) out.colors = floats_of(out.model, primitive.attributes.at("COLOR_0"), 3);
  if (primitive.attributes.count("TEXCOORD_0"))
    out.uvs = floats_of(out.model, primitive.attributes.at("TEXCOORD_0"), 2);
  const auto& indices = out.model.accessors[primitive.indices];
  const auto& view = out.model.bufferViews[indices.bufferView];
  const auto* rows = reinterpret_cast<const std::uint32_t*>(out.model.buffers[0].data.data() + view.byteOffset);
  out.faces.assign(rows, rows + indices.count);
  return out;
}

// Pixel colors of a .glb from the cameras: each covered pixel blends its
// face's per-vertex values with the rasterizer's barycentrics; `shade` turns
// the blended value into a color. Background: (-1,-1,-1).
template <typename Shade>
at::Tensor render_glb(const LoadedGlb& glb, const Cameras& cameras, int size, Shade&& shade) {
  const auto vertices = at::from_blob(const_cast<float*>(glb.positions.data()),
                                      {static_cast<std::int64_t>(glb.positions.size() / 3), 3}, at::kFloat);
  const auto faces = at::from_blob(const_cast<std::int64_t*>(glb.faces.data()),
                                   {static_cast<std::int64_t>(glb.faces.size() / 3), 3}, at::kLong);
  RasterizeOptions options;
  options.height = options.width = size;
  options.cull_backfaces = false;  // the material is double-sided; the z-buffer decides
  const RasterOutput raster = rasterize_forward(to_clip_space(vertices, cameras.mvp()), faces, options);
  at::Tensor image = at::full({cameras.size(), size, size, 3}, -1.f);
  auto pixels = image.accessor<float, 4>();
  const auto face_id = raster.face_id.accessor<std::int64_t, 3>();
  const auto bary = raster.bary.accessor<float, 4>();
  for (std::int64_t b = 0; b < cameras.size(); ++b) {
    for (int y = 0; y < size; ++y) {
      for (int x = 0; x < size; ++x) {
        const std::int64_t f = face_id[b][y][x];
        if (f < 0) continue;
        const Vec3 color = shade(&glb.faces[3 * f], std::array<float, 3>{bary[b][y][x][0], bary[b][y][x][1],
                                                                         bary[b][y][x][2]});
        for (int k = 0; k < 3; ++k) pixels[b][y][x][k] = color[k];
      }
    }
  }
  return image;
}

TEST(TextureBake, RendersOfTheTexturedAndTheVertexColoredGlbAgree) {
  TempDir dir;
  Mesh mesh = shared_mesh("teapot.obj");
  save_mesh(mesh, dir.path() / "mesh.glb");
  save_textured_mesh(mesh, dir.path() / "textured", AtlasOptions{1024});
  const LoadedGlb plain = load_glb(dir.path() / "mesh.glb");
  const LoadedGlb textured = load_glb(dir.path() / "textured" / "mesh.glb");
  ASSERT_TRUE(textured.colors.empty());
  ASSERT_EQ(textured.faces.size(), plain.faces.size());
  ASSERT_EQ(textured.model.images.size(), 1u);
  const tinygltf::Image& image = textured.model.images[0];  // decoded by tinygltf from the BIN chunk's PNG
  ASSERT_EQ(image.width, 1024);
  ASSERT_EQ(image.height, 1024);
  ASSERT_EQ(image.bits, 8);
  ASSERT_GE(image.component, 3);  // tinygltf widens RGB to RGBA by default
  ASSERT_EQ(textured.model.materials.at(0).pbrMetallicRoughness.baseColorTexture.index, 0);

  // Six cameras around the (unnormalized) teapot, looking at its center.
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (std::size_t i = 0; i < plain.positions.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], plain.positions[i]), hi[i % 3] = std::max(hi[i % 3], plain.positions[i]);
  }
  const float extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  auto centered = [&](std::vector<float> p) {
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = (p[i] - 0.5f * (lo[i % 3] + hi[i % 3])) / extent;
    return p;
  };
  LoadedGlb plain_unit = plain, textured_unit = textured;
  plain_unit.positions = centered(plain.positions);
  textured_unit.positions = centered(textured.positions);
  const at::Tensor azim = at::linspace(0, 2 * M_PI * 5 / 6, 6), elev = at::full({6}, 0.4), radius = at::full({6}, 1.2);
  const Cameras cameras = orbit_cameras(radius, elev, azim);
  const int size = 256;

  const at::Tensor by_colors = render_glb(plain_unit, cameras, size, [&](const std::int64_t* face, auto w) {
    Vec3 c(0, 0, 0);
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) c[d] += w[k] * plain.colors[3 * face[k] + d];
    }
    return c;
  });
  const at::Tensor by_texture = render_glb(textured_unit, cameras, size, [&](const std::int64_t* face, auto w) {
    float u = 0, v = 0;
    for (int k = 0; k < 3; ++k) u += w[k] * textured.uvs[2 * face[k]], v += w[k] * textured.uvs[2 * face[k] + 1];
    return sample_linear(image.image.data(), image.width, image.component, u, v);
  });
  const at::Tensor covered = by_colors.select(3, 0) >= 0;
  ASSERT_TRUE(at::equal(covered, by_texture.select(3, 0) >= 0)) << "the two files' geometry covers other pixels";
  const std::int64_t pixels = covered.sum().item<std::int64_t>();
  ASSERT_GT(pixels, 6 * size * size / 10) << "the teapot fills a good part of each view";
  const at::Tensor error = (by_colors - by_texture).abs().masked_select(covered.unsqueeze(3).expand({-1, -1, -1, 3}));
  const double mean = error.mean().item<double>(), worst = error.max().item<double>();
  const double p99 = std::get<0>(error.sort()).select(0, static_cast<std::int64_t>(0.99 * (error.numel() - 1))).item<double>();
  std::printf("[bake] renders, %lld pixels: mean %.5f, 99th percentile %.5f, worst %.5f\n",
              static_cast<long long>(pixels), mean, p99, worst);
  EXPECT_LT(mean, kMeanTolerance);
  EXPECT_LT(worst, kWorstTolerance);
}

TEST(TextureBake, WritesObjMtlPngAndGlbThatReferToEachOther) {
  TempDir dir;
  const Mesh mesh = with_smooth_colors(make_icosphere(3));
  const UvAtlas atlas = save_textured_mesh(mesh, dir.path() / "out" / "textured", AtlasOptions{256});
  const auto folder = dir.path() / "out" / "textured";
  for (const char* file : {"mesh.obj", "mesh.mtl", "mesh.png", "mesh.glb"})
    EXPECT_TRUE(std::filesystem::exists(folder / file)) << file;
  const std::string png = testing::slurp(folder / "mesh.png");
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  auto big_endian = [&png](std::size_t at) {
    std::uint32_t value = 0;
    for (std::size_t i = 0; i < 4; ++i) value = value << 8 | static_cast<std::uint8_t>(png[at + i]);
    return value;
  };
  EXPECT_EQ(big_endian(16), 256u) << "IHDR width";
  EXPECT_EQ(big_endian(20), 256u) << "IHDR height";
  EXPECT_NE(testing::slurp(folder / "mesh.mtl").find("map_Kd mesh.png"), std::string::npos);
  const std::string obj = testing::slurp(folder / "mesh.obj");
  EXPECT_NE(obj.find("mtllib mesh.mtl"), std::string::npos);
  // The OBJ's vt rows are the glb's TEXCOORD_0 rows with v flipped (OBJ's v runs up).
  const testing::GlbFile glb = testing::parse_glb(testing::slurp(folder / "mesh.glb"));
  const auto& attributes = glb.json["meshes"][0]["primitives"][0]["attributes"];
  const std::vector<float> uvs = testing::glb_floats(glb, attributes["TEXCOORD_0"], 2);
  std::istringstream lines(obj);
  std::size_t vt = 0, v = 0, f = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("vt ", 0) == 0) {
      float u = 0, w = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "vt %f %f", &u, &w), 2);
      ASSERT_LT(2 * vt + 1, uvs.size());
      EXPECT_FLOAT_EQ(u, uvs[2 * vt]);
      EXPECT_NEAR(w, 1.0 - uvs[2 * vt + 1], 1e-6);
      ++vt;
    }
    v += line.rfind("v ", 0) == 0;
    f += line.rfind("f ", 0) == 0;
  }
  EXPECT_EQ(2 * vt, uvs.size());
  EXPECT_EQ(v, mesh.n_vertices());
  EXPECT_EQ(f, mesh.n_faces());
  EXPECT_GT(vt, mesh.n_vertices()) << "seams split vertices";
  EXPECT_GT(atlas.charts, 1);
  // And our own reader takes the textured OBJ back (positions and faces).
  const Mesh back = load_mesh(folder / "mesh.obj").mesh;
  EXPECT_EQ(back.n_vertices(), mesh.n_vertices());
  EXPECT_EQ(back.n_faces(), mesh.n_faces());
}

TEST(TextureBake, NoColorsOrAnUnwritableFolderThrowAndLeaveNothing) {
  TempDir dir;
  EXPECT_THROW(save_textured_mesh(make_icosphere(1), dir.path() / "t", AtlasOptions{64}), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "t"));
  std::ofstream(dir.path() / "a-file") << "x";  // a file where a folder should be: unwritable even for root
  EXPECT_THROW(save_textured_mesh(with_smooth_colors(make_icosphere(1)), dir.path() / "a-file" / "t", AtlasOptions{64}),
               FileAccessError);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

}  // namespace
}  // namespace r3m
