// Mesh <-> tensor conversions keep the id order explicit, and ids survive
// topology changes and garbage collection.
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include <set>

#include "r3m/core/errors.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"

namespace r3m {
namespace {

TEST(Tensors, ShapesAndDtypes) {
  const MeshTensors t = to_tensors(make_icosphere(1));
  EXPECT_EQ(t.vertices.sizes(), (at::IntArrayRef{42, 3}));
  EXPECT_EQ(t.vertices.scalar_type(), at::kFloat);
  EXPECT_EQ(t.faces.sizes(), (at::IntArrayRef{80, 3}));
  EXPECT_EQ(t.faces.scalar_type(), at::kLong);
  EXPECT_EQ(t.ids.sizes(), (at::IntArrayRef{42}));
  EXPECT_FALSE(t.colors.defined());
  EXPECT_TRUE(at::equal(t.ids, at::arange(42, at::kLong)));
}

TEST(Tensors, RoundTripKeepsIdsAndColors) {
  const at::Tensor v = at::rand({4, 3});
  const at::Tensor f = at::tensor(std::vector<int64_t>{0, 1, 2, 0, 2, 3}, at::kLong).view({2, 3});
  const at::Tensor ids = at::tensor(std::vector<int64_t>{40, 7, 19, 3}, at::kLong);
  const at::Tensor c = at::rand({4, 3});
  const MeshTensors back = to_tensors(from_tensors(v, f, ids, c));
  EXPECT_TRUE(at::equal(back.vertices, v));
  EXPECT_TRUE(at::equal(back.faces, f));
  EXPECT_TRUE(at::equal(back.ids, ids));
  EXPECT_TRUE(at::equal(back.colors, c));
}

TEST(Tensors, BadShapesAreNamed) {
  const at::Tensor v = at::rand({4, 3});
  try {
    from_tensors(v, at::zeros({2, 4}, at::kLong));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("faces must be int64 [N,3], got [2,4]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(from_tensors(v, at::zeros({2, 3}, at::kInt)), InputError);
  EXPECT_THROW(from_tensors(v, at::full({1, 3}, 9, at::kLong)), IndexRangeError);
  EXPECT_THROW(from_tensors(v, at::zeros({0, 3}, at::kLong), at::tensor(std::vector<int64_t>{1, 1, 2, 3})),
               InputError);
}

TEST(Tensors, IdsSurviveCollapseAndGarbageCollection) {
  Mesh mesh = make_icosphere(2);
  TriMesh& tri = mesh.tri();
  const std::size_t before = mesh.n_vertices();
  // Collapse one edge: the halfedge's from-vertex disappears.
  const auto h = tri.halfedge_handle(TriMesh::EdgeHandle(10), 0);
  const VertexId gone = mesh.id(tri.from_vertex_handle(h));
  const VertexId kept = mesh.id(tri.to_vertex_handle(h));
  const Vec3 kept_position = tri.point(tri.to_vertex_handle(h));
  ASSERT_TRUE(tri.is_collapse_ok(h));
  tri.collapse(h);
  mesh.garbage_collection();
  EXPECT_EQ(mesh.n_vertices(), before - 1);
  const MeshTensors t = to_tensors(mesh);
  std::set<int64_t> ids(t.ids.data_ptr<int64_t>(), t.ids.data_ptr<int64_t>() + t.ids.numel());
  EXPECT_EQ(ids.size(), mesh.n_vertices()) << "unique";
  EXPECT_EQ(ids.count(static_cast<int64_t>(gone)), 0u);
  ASSERT_EQ(ids.count(static_cast<int64_t>(kept)), 1u);
  for (int64_t row = 0; row < t.ids.numel(); ++row) {
    if (t.ids[row].item<int64_t>() == static_cast<int64_t>(kept)) {
      EXPECT_EQ(t.vertices[row][0].item<float>(), kept_position[0]) << "row order follows ids";
    }
  }
  const auto added = mesh.add_vertex(Vec3(0, 0, 0));
  EXPECT_EQ(mesh.id(added), before) << "ids are never reused";
}

TEST(Tensors, SetPositionsAndCopies) {
  Mesh mesh = make_cube();
  Mesh copy = mesh;
  set_positions(mesh, at::zeros({8, 3}));
  EXPECT_EQ(mesh.tri().point(TriMesh::VertexHandle(5)), Vec3(0, 0, 0));
  EXPECT_NE(copy.tri().point(TriMesh::VertexHandle(5)), Vec3(0, 0, 0)) << "copies are deep";
  EXPECT_EQ(copy.id(TriMesh::VertexHandle(5)), 5u);
  EXPECT_THROW(set_positions(mesh, at::zeros({7, 3})), InputError);
}

}  // namespace
}  // namespace r3m
