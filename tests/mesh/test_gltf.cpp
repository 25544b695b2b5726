// .glb output: read back by tinygltf and by an independent reader of the GLB
// container (glb_reader.h), colors against the PLY.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "r3m/core/errors.h"
#include "r3m/mesh/gltf.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/primitives.h"
#include "../common/temp_dir.h"
#include "glb_reader.h"

namespace r3m {
namespace {

using testing::GlbFile;
using testing::TempDir;
using testing::glb_floats;
using testing::parse_glb;

// Colors off the 8-bit grid, so the PLY's uchar colors differ from the stored floats.
Mesh colored_candle() {
  Mesh mesh = load_mesh(std::filesystem::path(R3M_SHARED_DATA) / "meshes" / "candle.obj").mesh;
  for (auto v : mesh.tri().vertices()) {
    const Vec3 p = mesh.tri().point(v);
    mesh.tri().set_color(v, Vec3(0.5f + 0.5f * std::sin(7.3f * p[0]), 0.5f + 0.5f * std::cos(5.1f * p[1]),
                                 0.5f + 0.49f * std::sin(3.7f * p[2] + 1.f)));
  }
  mesh.set_has_colors(true);
  return mesh;
}

TEST(Glb, ContainerAndColorsMatchThePly) {
  TempDir dir;
  const Mesh mesh = colored_candle();
  save_mesh(mesh, dir.path() / "candle.glb");
  save_mesh(mesh, dir.path() / "candle.ply");
  const GlbFile glb = parse_glb(testing::slurp(dir.path() / "candle.glb"));
  ASSERT_EQ(glb.json["asset"]["version"], "2.0");
  const auto& attributes = glb.json["meshes"][0]["primitives"][0]["attributes"];
  const std::vector<float> positions = glb_floats(glb, attributes["POSITION"], 3);
  const std::vector<float> colors = glb_floats(glb, attributes["COLOR_0"], 3);
  const std::vector<float> normals = glb_floats(glb, attributes["NORMAL"], 3);
  const MeshSoup ply = read_mesh_soup(dir.path() / "candle.ply");
  ASSERT_EQ(colors.size(), ply.colors.size() * 3);
  ASSERT_EQ(ply.colors.size(), mesh.n_vertices());
  // The PLY rounds each channel to k/255: the glb's float equals it to half a step.
  float worst = 0;
  for (std::size_t i = 0; i < ply.colors.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, std::fabs(colors[3 * i + k] - ply.colors[i][k]));
      ASSERT_EQ(positions[3 * i + k], ply.positions[i][k]) << "vertex " << i;
    }
    const float length = std::hypot(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
    ASSERT_NEAR(length, 1.f, 1e-5f) << "normal " << i;
  }
  EXPECT_LE(worst, 0.5f / 255.f + 1e-6f);
  // The same triangles, corner for corner.
  const std::vector<std::uint32_t> indices = testing::glb_indices(glb);
  ASSERT_EQ(indices.size(), ply.indices.size());
  for (std::size_t c = 0; c < indices.size(); ++c) ASSERT_EQ(indices[c], ply.indices[c]) << "corner " << c;
  EXPECT_GT(worst, 0.f) << "colors off the 8-bit grid: the test would not see a quantization";
  // And the glb holds exactly what the mesh stores (no sRGB conversion).
  int i = 0;
  for (auto v : mesh.tri().vertices()) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(colors[3 * i + k], mesh.tri().color(v)[k]);
    ++i;
  }
}

TEST(Glb, TinygltfReadsWhatWasWritten) {
  TempDir dir;
  const Mesh mesh = colored_candle();
  save_mesh(mesh, dir.path() / "candle.glb");
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &error, &warning, (dir.path() / "candle.glb").string()))
      << error;
  EXPECT_TRUE(warning.empty()) << warning;
  ASSERT_EQ(model.meshes.size(), 1u);
  const auto& primitive = model.meshes[0].primitives[0];
  EXPECT_EQ(primitive.mode, TINYGLTF_MODE_TRIANGLES);
  const auto& indices = model.accessors[primitive.indices];
  EXPECT_EQ(indices.count, mesh.n_faces() * 3);
  const auto& position = model.accessors[primitive.attributes.at("POSITION")];
  EXPECT_EQ(position.count, mesh.n_vertices());
  ASSERT_EQ(position.minValues.size(), 3u);
  const auto& color = model.accessors[primitive.attributes.at("COLOR_0")];
  const auto& view = model.bufferViews[color.bufferView];
  const auto* rows = reinterpret_cast<const float*>(model.buffers[view.buffer].data.data() + view.byteOffset);
  int i = 0;
  for (auto v : mesh.tri().vertices()) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(rows[3 * i + k], mesh.tri().color(v)[k]);
    ++i;
  }
  // Faces in the same order and winding as the mesh's.
  const auto& index_view = model.bufferViews[indices.bufferView];
  const auto* corners =
      reinterpret_cast<const std::uint32_t*>(model.buffers[0].data.data() + index_view.byteOffset);
  std::size_t c = 0;
  for (auto f : mesh.tri().faces()) {
    for (auto v : f.vertices()) ASSERT_EQ(corners[c++], static_cast<std::uint32_t>(v.idx()));
  }
}

TEST(Glb, TextureAndUvsGoIntoTheBinChunk) {
  GlbMesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  mesh.uvs = {{0.f, 1.f}, {1.f, 1.f}, {0.f, 0.f}};
  mesh.faces = {{0, 1, 2}};
  mesh.base_color_png = std::string("\x89PNG\r\n\x1a\n", 8) + "not decoded by the writer";
  std::ostringstream out;
  write_glb(mesh, out);
  const GlbFile glb = parse_glb(out.str());
  ASSERT_EQ(glb.json["images"].size(), 1u);
  EXPECT_EQ(glb.json["images"][0]["mimeType"], "image/png");
  const auto& view = glb.json["bufferViews"][glb.json["images"][0]["bufferView"].get<int>()];
  EXPECT_EQ(glb.bin.substr(view.value("byteOffset", 0), view["byteLength"].get<std::size_t>()), mesh.base_color_png);
  EXPECT_EQ(glb.json["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"], 0);
  const auto& attributes = glb.json["meshes"][0]["primitives"][0]["attributes"];
  EXPECT_EQ(glb_floats(glb, attributes["TEXCOORD_0"], 2), (std::vector<float>{0, 1, 1, 1, 0, 0}));
  EXPECT_FALSE(attributes.contains("COLOR_0"));
}

TEST(Glb, InconsistentArraysAreRefused) {
  GlbMesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  mesh.faces = {{0, 1, 3}};
  std::ostringstream out;
  EXPECT_THROW(write_glb(mesh, out), InputError);
  mesh.faces = {{0, 1, 2}};
  mesh.colors = {Vec3(1, 1, 1)};
  EXPECT_THROW(write_glb(mesh, out), InputError);
  mesh.colors.clear();
  mesh.uvs = {{0, 0}, {0, 0}, {0, 0}};
  EXPECT_THROW(write_glb(mesh, out), InputError);  // uvs without a texture
}

TEST(Glb, UnwritableTargetThrowsAndLeavesNothing) {
  TempDir dir;
  std::ofstream(dir.path() / "a-file") << "x";  // a file where a folder should be: unwritable even for root
  EXPECT_THROW(save_mesh(make_icosphere(1), dir.path() / "a-file" / "mesh.glb"), FileAccessError);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

}  // namespace
}  // namespace r3m
