// Generated meshes: counts, closedness, genus and outward orientation.
#include <gtest/gtest.h>

#include "r3m/core/errors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"

namespace r3m {
namespace {

// Positive for a closed mesh whose faces wind counter-clockwise seen from outside.
double signed_volume(const TriMesh& tri) {
  double volume = 0;
  for (auto f : tri.faces()) {
    std::vector<OpenMesh::Vec3d> p;
    for (auto v : tri.fv_range(f)) p.emplace_back(tri.point(v));
    volume += OpenMesh::dot(p[0], OpenMesh::cross(p[1], p[2])) / 6.0;
  }
  return volume;
}

void expect_closed_sphere_like(const Mesh& mesh) {
  const MeshStats s = compute_stats(mesh);
  EXPECT_EQ(s.boundary_loops, 0u);
  EXPECT_EQ(s.components, 1u);
  EXPECT_EQ(s.euler, 2);
  EXPECT_EQ(s.genus, 0);
  EXPECT_TRUE(s.manifold);
  EXPECT_GT(signed_volume(mesh.tri()), 0.0) << "faces point outwards";
}

TEST(Primitives, Cube) {
  const Mesh cube = make_cube(2.f);
  EXPECT_EQ(cube.n_vertices(), 8u);
  EXPECT_EQ(cube.n_faces(), 12u);
  expect_closed_sphere_like(cube);
  EXPECT_NEAR(signed_volume(cube.tri()), 8.0, 1e-5);
}

TEST(Primitives, IcosphereLevels) {
  for (int level = 0; level <= 3; ++level) {
    const Mesh sphere = make_icosphere(level, 1.f);
    EXPECT_EQ(sphere.n_vertices(), static_cast<std::size_t>(10 * (1 << (2 * level)) + 2));
    expect_closed_sphere_like(sphere);
    for (auto v : sphere.tri().vertices()) EXPECT_NEAR(sphere.tri().point(v).norm(), 1.f, 1e-5f);
  }
  EXPECT_LT(make_icosphere(3, 1.f).n_vertices(), make_icosphere(4, 1.f).n_vertices());
  EXPECT_NEAR(signed_volume(make_icosphere(4, 1.f).tri()), 4.0 / 3.0 * M_PI, 0.02);
}

TEST(Primitives, Cylinder) {
  const Mesh cylinder = make_cylinder(24, 4, 0.5f, 2.f);
  EXPECT_EQ(cylinder.n_vertices(), 24u * 5 + 2);
  expect_closed_sphere_like(cylinder);
}

TEST(Primitives, BadParameters) {
  EXPECT_THROW(make_icosphere(-1), ConfigError);
  EXPECT_THROW(make_icosphere(9), ConfigError);
  EXPECT_THROW(make_cylinder(2, 1), ConfigError);
  EXPECT_THROW(make_cylinder(8, 0), ConfigError);
}

}  // namespace
}  // namespace r3m
