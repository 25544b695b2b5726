// Export then import reproduces the mesh: PLY exactly, OBJ to 6 decimals.
#include <gtest/gtest.h>

#include "r3m/mesh/io.h"
#include "r3m/mesh/normalize.h"
#include "r3m/mesh/primitives.h"
#include "../common/temp_dir.h"

namespace r3m {
namespace {

using testing::TempDir;

// Colors on the 8-bit grid, so a PLY (uchar colors) can round-trip them exactly.
Mesh colored_icosphere() {
  Mesh mesh = make_icosphere(2);
  int i = 0;
  for (auto v : mesh.tri().vertices()) {
    mesh.tri().set_color(v, Vec3(static_cast<float>(i % 256), static_cast<float>((i * 37) % 256),
                                 static_cast<float>((i * 101) % 256)) / 255.f);
    ++i;
  }
  mesh.set_has_colors(true);
  return mesh;
}

void expect_same_mesh(const Mesh& a, const Mesh& b, float position_tolerance, float color_tolerance) {
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_faces(), b.n_faces());
  ASSERT_EQ(a.has_colors(), b.has_colors());
  for (std::size_t i = 0; i < a.n_vertices(); ++i) {
    const TriMesh::VertexHandle v(static_cast<int>(i));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a.tri().point(v)[k], b.tri().point(v)[k], position_tolerance);
      if (a.has_colors()) {
        EXPECT_NEAR(a.tri().color(v)[k], b.tri().color(v)[k], color_tolerance);
      }
    }
  }
  for (std::size_t f = 0; f < a.n_faces(); ++f) {
    const TriMesh::FaceHandle fa(static_cast<int>(f)), fb(static_cast<int>(f));
    std::vector<int> ca, cb;
    for (auto v : a.tri().fv_range(fa)) ca.push_back(v.idx());
    for (auto v : b.tri().fv_range(fb)) cb.push_back(v.idx());
    EXPECT_EQ(ca, cb) << "face " << f;
  }
}

TEST(RoundTrip, PlyIsExact) {
  TempDir dir;
  const Mesh mesh = colored_icosphere();
  save_mesh(mesh, dir.path() / "sphere.ply");
  const BuiltMesh back = load_mesh(dir.path() / "sphere.ply");
  EXPECT_TRUE(back.report.warnings.empty());
  expect_same_mesh(mesh, back.mesh, 0.f, 0.f);
}

TEST(RoundTrip, ObjTo6Decimals) {
  TempDir dir;
  const Mesh mesh = colored_icosphere();
  save_mesh(mesh, dir.path() / "sphere.obj");
  const BuiltMesh back = load_mesh(dir.path() / "sphere.obj");
  expect_same_mesh(mesh, back.mesh, 1e-6f, 1e-6f);
}

TEST(RoundTrip, ObjWithoutColorsStaysUncolored) {
  TempDir dir;
  save_mesh(make_cube(), dir.path() / "cube.obj");
  const BuiltMesh back = load_mesh(dir.path() / "cube.obj");
  EXPECT_FALSE(back.mesh.has_colors());
  expect_same_mesh(make_cube(), back.mesh, 1e-6f, 0.f);
}

TEST(RoundTrip, ObjWithTexcoordsNormalsAndMaterialIsRead) {
  TempDir dir;
  const auto path = dir.write("tex.obj",
                              "mtllib missing.mtl\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nvt 0 0\nvt 1 0\n"
                              "vt 0 1\nvn 0 0 1\nusemtl red\nf 1/1/1 2/2/1 3/3/1\n");
  const BuiltMesh back = load_mesh(path);
  ASSERT_EQ(back.mesh.n_faces(), 1u);
  ASSERT_TRUE(back.mesh.has_colors());
  EXPECT_EQ(back.mesh.tri().color(TriMesh::VertexHandle(1)), Vec3(0, 1, 0));
}

TEST(Normalize, UnitBoxAndInverse) {
  Mesh mesh = make_cylinder(16, 2, 3.f, 10.f);
  for (auto v : mesh.tri().vertices()) mesh.tri().set_point(v, mesh.tri().point(v) + Vec3(5, -2, 7));
  const Mesh original = mesh;
  const NormalizeTransform t = normalize(mesh);
  const BoundingBox box = bounding_box(mesh);
  const Vec3 extent = box.max - box.min;
  EXPECT_NEAR(std::max({extent[0], extent[1], extent[2]}), 1.f, 1e-6f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(box.min[k] + box.max[k], 0.f, 1e-6f) << "centered";
  denormalize(mesh, t);
  expect_same_mesh(original, mesh, 1e-5f, 0.f);
}

TEST(Normalize, SinglePointKeepsScale) {
  const Mesh mesh = Mesh::from_arrays({{2, 2, 2}}, {});
  EXPECT_EQ(unit_box_transform(mesh).scale, 1.f);
}

}  // namespace
}  // namespace r3m
