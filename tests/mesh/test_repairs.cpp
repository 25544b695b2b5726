// Repairs of fixable problems, on small soups built by hand.
#include <gtest/gtest.h>

#include "r3m/mesh/stats.h"
#include "r3m/mesh/validate.h"

namespace r3m {
namespace {

MeshSoup soup_of(std::vector<Vec3> positions, const std::vector<std::vector<std::int64_t>>& polygons) {
  MeshSoup soup;
  soup.positions = std::move(positions);
  for (const auto& p : polygons) {
    soup.indices.insert(soup.indices.end(), p.begin(), p.end());
    soup.polygon_sizes.push_back(static_cast<std::uint32_t>(p.size()));
  }
  return soup;
}

bool all_vertices_manifold(const TriMesh& tri) {
  for (auto v : tri.vertices()) {
    if (!tri.is_manifold(v)) return false;
  }
  return true;
}

TEST(Repair, QuadIsTriangulated) {
  const auto built = build_mesh(soup_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}}), "quad");
  EXPECT_EQ(built.mesh.n_faces(), 2u);
  EXPECT_EQ(built.report.polygons_triangulated, 1u);
  EXPECT_EQ(built.report.warnings.size(), 1u);
}

TEST(Repair, DegenerateDuplicateAndUnreferencedAreDropped) {
  const auto built = build_mesh(soup_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {5, 5, 5}},
                                        {{0, 1, 2}, {2, 1, 0}, {0, 1, 3}, {0, 0, 1}}),
                                "soup");
  EXPECT_EQ(built.mesh.n_faces(), 1u);
  EXPECT_EQ(built.mesh.n_vertices(), 3u);
  EXPECT_EQ(built.report.duplicate_faces, 1u);
  EXPECT_EQ(built.report.degenerate_faces, 2u) << "collinear and repeated-corner faces";
  EXPECT_EQ(built.report.unreferenced_vertices, 2u);
}

TEST(Repair, BowtieVertexIsSplit) {
  // Two triangles touching at vertex 0 only.
  const auto built = build_mesh(soup_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}},
                                        {{0, 1, 2}, {0, 3, 4}}),
                                "bowtie");
  EXPECT_EQ(built.report.nonmanifold_vertices, 1u);
  EXPECT_EQ(built.mesh.n_vertices(), 6u);
  EXPECT_EQ(count_components(built.mesh.tri()), 2u);
  EXPECT_TRUE(all_vertices_manifold(built.mesh.tri()));
  EXPECT_FALSE(built.report.input_manifold());
}

TEST(Repair, ThirdFaceOnAnEdgeIsDetached) {
  const auto built = build_mesh(soup_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                                        {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}),
                                "fin");
  EXPECT_EQ(built.report.nonmanifold_edges, 1u);
  EXPECT_EQ(built.mesh.n_faces(), 3u);
  EXPECT_EQ(count_components(built.mesh.tri()), 2u);
  EXPECT_TRUE(all_vertices_manifold(built.mesh.tri()));
}

TEST(Repair, MinorityOrientationIsFlipped) {
  // A fan of three faces around vertex 0; the middle one is wound backwards.
  const auto built = build_mesh(soup_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 1, 0}},
                                        {{0, 1, 2}, {0, 3, 2}, {0, 3, 4}}),
                                "fan");
  EXPECT_EQ(built.report.reoriented_faces, 1u);
  EXPECT_EQ(built.mesh.n_faces(), 3u);
  EXPECT_EQ(built.report.detached_faces, 0u);
  for (auto f : built.mesh.tri().faces()) {
    EXPECT_GT(built.mesh.tri().calc_face_normal(f)[2], 0.f) << "all faces agree with the majority (+z)";
  }
}

TEST(Repair, CleanCubeNeedsNoRepair) {
  MeshSoup soup;
  soup.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  for (auto f : std::vector<std::array<int, 3>>{{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                                {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}}) {
    soup.indices.insert(soup.indices.end(), f.begin(), f.end());
    soup.polygon_sizes.push_back(3);
  }
  const auto built = build_mesh(soup, "cube");
  EXPECT_TRUE(built.report.warnings.empty());
  EXPECT_TRUE(built.report.input_manifold());
  EXPECT_EQ(compute_stats(built.mesh).euler, 2);
}

}  // namespace
}  // namespace r3m
