// Decimation, uniform subdivision and the Chamfer / normal-consistency metrics.
#include <gtest/gtest.h>

#include <cmath>

#include "r3m/core/errors.h"
#include "r3m/eval/coarsen.h"
#include "r3m/eval/mesh_compare.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "r3m/remesh/quality.h"
#include "../common/shared_data.h"

namespace r3m {
namespace {

using testing::kData;

TEST(Decimate, ReachesTheTargetAndKeepsAClosedManifold) {
  const Mesh sphere = make_icosphere(3);  // 642 vertices
  const Mesh coarse = decimate(sphere, 300);
  EXPECT_LE(coarse.n_vertices(), 300u);
  EXPECT_GE(coarse.n_vertices(), 290u);
  const MeshStats stats = compute_stats(coarse);
  EXPECT_TRUE(stats.manifold);
  EXPECT_EQ(stats.boundary_loops, 0u);
  EXPECT_EQ(stats.euler, 2);
  // A quadric decimation of a sphere stays close to it: area within 5 %.
  EXPECT_NEAR(surface_area(coarse.tri()), surface_area(sphere.tri()), 0.05 * surface_area(sphere.tri()));
}

TEST(Decimate, LeavesASmallMeshAndRefusesTinyTargets) {
  const Mesh cube = make_cube();
  EXPECT_EQ(decimate(cube, 100).n_vertices(), 8u);
  EXPECT_THROW(decimate(cube, 3), InputError);
  EXPECT_THROW(decimate(Mesh(), 100), InputError);
}

TEST(SubdivideMidpoint, QuadruplesFacesAndKeepsTheSurface) {
  const Mesh sphere = make_icosphere(1);
  const Mesh fine = subdivide_midpoint(sphere);
  EXPECT_EQ(fine.n_vertices(), sphere.n_vertices() + sphere.n_edges());
  EXPECT_EQ(fine.n_faces(), 4 * sphere.n_faces());
  EXPECT_NEAR(surface_area(fine.tri()), surface_area(sphere.tri()), 1e-5);
  const MeshStats stats = compute_stats(fine);
  EXPECT_TRUE(stats.manifold);
  EXPECT_EQ(stats.euler, 2);
  // Every face keeps its orientation: total signed volume is unchanged.
  auto volume = [](const Mesh& m) {
    double v = 0;
    for (auto f : m.tri().faces()) {
      Vec3 p[3];
      int k = 0;
      for (auto x : f.vertices()) p[k++] = m.tri().point(x);
      v += OpenMesh::dot(p[0], OpenMesh::cross(p[1], p[2])) / 6.0;
    }
    return v;
  };
  EXPECT_NEAR(volume(fine), volume(sphere), 1e-6);
}

TEST(SampleSurface, SamplesLieOnTheSurfaceAndRepeatForASeed) {
  const Mesh cube = make_cube(2.f);
  const SurfaceSamples a = sample_surface(cube, 5000, 7), b = sample_surface(cube, 5000, 7);
  ASSERT_EQ(a.points.size(), 5000u);
  int on_top = 0;
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const Vec3& p = a.points[i];
    const float largest = std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
    EXPECT_NEAR(largest, 1.f, 1e-5);
    EXPECT_NEAR(a.normals[i].norm(), 1.f, 1e-5);
    EXPECT_EQ(p, b.points[i]);
    on_top += p[1] > 0.9999f;
  }
  // Area-uniform: each of the 6 equal faces gets about 1/6.
  EXPECT_NEAR(on_top / 5000.0, 1.0 / 6.0, 0.03);
  EXPECT_THROW(sample_surface(cube, 0, 0), InputError);
}

TEST(CompareMeshes, IdenticalShapesScoreNearPerfectAtAnyPlacement) {
  const Mesh sphere = make_icosphere(3);
  Mesh moved = sphere;
  for (auto v : moved.tri().vertices()) moved.tri().point(v) = moved.tri().point(v) * 3.f + Vec3(1.f, 2.f, 3.f);
  CompareOptions options;
  options.samples = 20000;
  const MeshComparison same = compare_meshes(moved, sphere, options);
  EXPECT_LT(same.chamfer, 2e-4);
  EXPECT_GT(same.normal_consistency, 0.99);
}

TEST(CompareMeshes, FinerApproximationsOfASphereScoreBetter) {
  const Mesh reference = make_icosphere(5);
  CompareOptions options;
  options.samples = 20000;
  const MeshComparison coarse = compare_meshes(make_icosphere(0), reference, options);
  const MeshComparison fine = compare_meshes(make_icosphere(2), reference, options);
  EXPECT_LT(fine.chamfer, coarse.chamfer);
  EXPECT_GT(fine.normal_consistency, coarse.normal_consistency);
  // A cube is far from a sphere.
  EXPECT_GT(compare_meshes(make_cube(), reference, options).chamfer, coarse.chamfer);
}

TEST(CompareMeshes, DecimatingASharedMeshCostsAccuracy) {
  const Mesh horse = load_mesh(kData + "/meshes/horse.obj").mesh;
  CompareOptions options;
  options.samples = 20000;
  const MeshComparison at_2000 = compare_meshes(decimate(horse, 2000), horse, options);
  const MeshComparison at_300 = compare_meshes(decimate(horse, 300), horse, options);
  EXPECT_LT(at_2000.chamfer, at_300.chamfer);
  EXPECT_GT(at_2000.normal_consistency, at_300.normal_consistency);
}

}  // namespace
}  // namespace r3m
