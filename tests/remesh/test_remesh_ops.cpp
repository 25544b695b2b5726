// The three operations one at a time: what each selects, and its caps.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "r3m/core/errors.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "r3m/remesh/quality.h"
#include "r3m/remesh/remesh.h"
#include "remesh_test_util.h"

namespace r3m {
namespace {

// The section 3.4 rule's operations (the target-length rule has its own tests).
RemeshOptions only(bool split, bool collapse, bool flip) {
  RemeshOptions o;
  o.sizing_rule = SizingRule::kPaper;
  o.split = split;
  o.collapse = collapse;
  o.flip = flip;
  return o;
}

using IdPair = std::pair<VertexId, VertexId>;
IdPair ordered(VertexId a, VertexId b) { return std::minmax(a, b); }

// Edges (as id pairs) adjacent to a vertex whose Kbar/K <= alpha in M^S.
std::set<IdPair> expected_splits(const Mesh& mesh, const at::Tensor& stylized, const RemeshOptions& o) {
  const DensityField field = compute_density(mesh, stylized, o.density);
  std::set<IdPair> out;
  for (auto v : mesh.tri().vertices()) {
    if (!(field.ratio[v.idx()] <= o.alpha)) continue;
    for (auto w : mesh.tri().vv_range(v)) out.insert(ordered(mesh.id(v), mesh.id(w)));
  }
  return out;
}

void expect_splits_exactly_where_selected(Mesh mesh, const at::Tensor& stylized, float alpha) {
  RemeshOptions o = only(true, false, false);
  o.alpha = alpha;
  const std::set<IdPair> expected = expected_splits(mesh, stylized, o);
  ASSERT_FALSE(expected.empty()) << "the test mesh must select something";
  const auto before = test::points_by_id(mesh);
  const RemeshReport report = remesh(mesh, stylized, o);
  std::set<IdPair> got;
  for (const SplitRecord& s : report.splits) {
    EXPECT_TRUE(got.insert(ordered(s.parents[0], s.parents[1])).second) << "edge split twice";
    const Vec3 mid = (before.at(s.parents[0]) + before.at(s.parents[1])) * 0.5f;
    EXPECT_LT((s.position - mid).norm(), 1e-6f);
    EXPECT_EQ(before.count(s.id), 0u) << "split vertex reused id " << s.id;
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(report.vertices_after, report.vertices_before + expected.size());
  // Nothing else moved or vanished.
  const auto after = test::points_by_id(mesh);
  for (const auto& [id, p] : before) EXPECT_EQ(after.at(id), p) << "vertex " << id;
}

TEST(RemeshSplit, IcosphereSplitsEdgesAroundTheStyledCapOnly) {
  const Mesh sphere = make_icosphere(3);
  expect_splits_exactly_where_selected(sphere, test::bumpy_positions(sphere, 0.05f, 0.25f), 0.5f);
}

TEST(RemeshSplit, CubeSplitsEdgesAroundAPulledCornerOnly) {
  const Mesh cube = make_cube();
  at::Tensor stylized = test::positions_of(cube);
  stylized[0] *= 1.6f;
  // Every vertex of an 8-vertex cube is a corner, so the contrast is mild:
  // the pulled corner's Kbar/K is about 0.91, the others above 0.97.
  expect_splits_exactly_where_selected(cube, stylized, 0.95f);
}

TEST(RemeshSplit, NewVerticesGetFreshIdsAndNextIdAdvances) {
  Mesh sphere = make_icosphere(3);
  const VertexId first_fresh = sphere.next_id();
  const RemeshReport report = remesh(sphere, test::bumpy_positions(sphere, 0.05f, 0.25f), only(true, false, false));
  ASSERT_FALSE(report.splits.empty());
  std::set<VertexId> fresh;
  for (const auto& s : report.splits) {
    EXPECT_GE(s.id, first_fresh);
    fresh.insert(s.id);
  }
  EXPECT_EQ(fresh.size(), report.splits.size());
  EXPECT_EQ(sphere.next_id(), first_fresh + report.splits.size());
}

TEST(RemeshSplit, StopsAtMaxVertices) {
  Mesh sphere = make_icosphere(3);
  RemeshOptions o = only(true, false, false);
  o.max_vertices = sphere.n_vertices() + 5;
  const RemeshReport report = remesh(sphere, test::bumpy_positions(sphere, 0.05f, 0.25f), o);
  EXPECT_GT(report.split_candidates, 5u);
  EXPECT_EQ(report.splits.size(), 5u);
  EXPECT_EQ(sphere.n_vertices(), o.max_vertices);
}

TEST(RemeshSplit, SkipsEdgesBelowTwiceTheMinimumLength) {
  Mesh sphere = make_icosphere(3);
  const at::Tensor stylized = test::bumpy_positions(sphere, 0.05f, 0.25f);
  const auto before = test::points_by_id(sphere);
  RemeshOptions o = only(true, false, false);
  o.min_edge_length = 0.04f;  // the sphere's edges are 0.06-0.1 long, its box 1 wide: 0.08 splits some
  const RemeshReport report = remesh(sphere, stylized, o);
  EXPECT_GT(report.splits.size(), 0u);
  EXPECT_LT(report.splits.size(), report.split_candidates);
  for (const auto& s : report.splits) {
    EXPECT_GE((before.at(s.parents[0]) - before.at(s.parents[1])).norm(), 2 * o.min_edge_length - 1e-6f);
  }
}

TEST(RemeshCollapse, FlatRegionsLoseVerticesAndKeepTheirBoundary) {
  Mesh grid = test::make_grid(10);
  at::Tensor stylized = test::positions_of(grid);
  stylized[5 * 11 + 5][2] = 1.f;  // a bump in the middle: the rest is flat by comparison
  const DensityField field = compute_density(grid, stylized);
  std::map<VertexId, float> ratio_of;
  for (std::size_t i = 0; i < field.ids.size(); ++i) ratio_of[field.ids[i]] = field.ratio[i];
  const RemeshOptions o = only(false, true, false);
  const RemeshReport report = remesh(grid, stylized, o);
  ASSERT_GT(report.collapses.size(), 0u);
  EXPECT_EQ(grid.n_vertices(), report.vertices_before - report.collapses.size());
  for (const auto& c : report.collapses) EXPECT_GE(ratio_of.at(c.removed), o.beta) << "collapsed a non-flat vertex";
  EXPECT_EQ(count_boundary_loops(grid.tri()), 1u);
  const MeshStats s = compute_stats(grid);
  EXPECT_EQ(s.euler, 1);
  for (auto f : grid.tri().faces()) EXPECT_GT(grid.tri().calc_face_normal(f)[2], 0.99f);
  // The grid's corners are the boundary's features: they stay.
  const auto after = test::points_by_id(grid);
  for (VertexId corner : {VertexId{0}, VertexId{10}, VertexId{110}, VertexId{120}}) EXPECT_EQ(after.count(corner), 1u);
}

TEST(RemeshCollapse, SurvivorsKeepTheirIdsAndNoLongEdgeAppears) {
  Mesh grid = test::make_grid(10);
  at::Tensor stylized = test::positions_of(grid);
  stylized[5 * 11 + 5][2] = 1.f;
  const DensityField field = compute_density(grid, stylized);
  float longest_limit = 0.f;
  for (std::size_t i = 0; i < field.ids.size(); ++i) longest_limit = std::max(longest_limit, field.mean_length[i]);
  const RemeshOptions o = only(false, true, false);
  const RemeshReport report = remesh(grid, stylized, o);
  const auto after = test::points_by_id(grid);
  for (const auto& c : report.collapses) {
    EXPECT_EQ(after.count(c.removed), 0u);
    if (after.count(c.survivor)) {
      EXPECT_EQ(after.at(c.survivor), c.position);
    }
  }
  for (auto e : grid.tri().edges()) {
    EXPECT_LE(grid.tri().calc_edge_length(e), o.collapse_length_factor * o.kappa_max * longest_limit + 1e-5f);
  }
}

TEST(RemeshCollapse, LiteralRuleCollapsesInHighComplexityRegions) {
  Mesh sphere = make_icosphere(3);
  const at::Tensor stylized = test::bumpy_positions(sphere, 0.05f, 0.25f);
  RemeshOptions o = only(false, true, false);
  o.collapse_rule = CollapseRule::kLiteral;
  o.beta = 0.4f;
  const DensityField field = compute_density(sphere, stylized);
  std::map<VertexId, float> ratio_of;
  for (std::size_t i = 0; i < field.ids.size(); ++i) ratio_of[field.ids[i]] = field.ratio[i];
  const RemeshReport report = remesh(sphere, stylized, o);
  EXPECT_GT(report.collapse_candidates, 0u);
  for (const auto& c : report.collapses) EXPECT_LE(ratio_of.at(c.removed), o.beta);
  o.beta = 0.6f;  // above alpha
  EXPECT_THROW(validate(o), ConfigError);
}

TEST(RemeshFlip, UnionJackGridFlipsTowardsValenceSix) {
  Mesh grid = test::make_grid(8, true);
  const long phi_before = valence_energy(grid.tri());
  const RemeshReport report = remesh(grid, test::positions_of(grid), only(false, false, true));
  ASSERT_GT(report.flips.size(), 0u);
  EXPECT_LT(valence_energy(grid.tri()), phi_before);
  // Planar flips keep the area and every normal up.
  EXPECT_NEAR(surface_area(grid.tri()), 64.0, 1e-4);
  for (auto f : grid.tri().faces()) EXPECT_GT(grid.tri().calc_face_normal(f)[2], 0.99f);
}

TEST(RemeshFlip, AppliedFlipsAreAnIndependentSet) {
  Mesh grid = test::make_grid(8, true);
  const RemeshReport report = remesh(grid, test::positions_of(grid), only(false, false, true));
  std::set<VertexId> touched;
  for (const auto& f : report.flips) {
    for (VertexId v : {f.old_edge[0], f.old_edge[1], f.new_edge[0], f.new_edge[1]}) {
      EXPECT_TRUE(touched.insert(v).second) << "vertex " << v << " in two flips";
    }
  }
}

TEST(RemeshFlip, NoFlipAcrossACrease) {
  Mesh cube = make_cube();
  // Every cube edge but the face diagonals is a 90-degree crease.
  const double area = surface_area(cube.tri());
  remesh(cube, test::positions_of(cube), only(false, false, true));
  EXPECT_NEAR(surface_area(cube.tri()), area, 1e-5);
}

TEST(Remesh, EmptySelectionIsANoOp) {
  Mesh sphere = make_icosphere(2);
  const Mesh copy = sphere;
  RemeshOptions o;
  o.sizing_rule = SizingRule::kPaper;
  o.alpha = 0.01f;
  o.beta = 1e6f;
  o.flip = false;
  const RemeshReport report = remesh(sphere, test::positions_of(sphere), o);
  EXPECT_FALSE(report.changed());
  EXPECT_EQ(report.split_candidates, 0u);
  EXPECT_EQ(report.vertices_after, report.vertices_before);
  EXPECT_EQ(test::points_by_id(sphere), test::points_by_id(copy));
  EXPECT_TRUE(at::equal(to_tensors(sphere).faces, to_tensors(copy).faces));
}

TEST(Remesh, EmptyMeshIsANoOp) {
  Mesh empty;
  const RemeshReport report = remesh(empty, test::positions_of(empty));
  EXPECT_FALSE(report.changed());
  EXPECT_EQ(report.vertices_after, 0u);
}

TEST(Remesh, NanPositionsAreRejectedAndTheMeshIsUntouched) {
  Mesh sphere = make_icosphere(1);
  at::Tensor stylized = test::positions_of(sphere);
  stylized[3][1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(remesh(sphere, stylized, {}), NonFiniteError);
  EXPECT_EQ(sphere.n_vertices(), 42u);
  Mesh broken = make_icosphere(1);
  broken.tri().set_point(TriMesh::VertexHandle(2), Vec3(std::numeric_limits<float>::infinity(), 0.f, 0.f));
  EXPECT_THROW(remesh(broken, test::positions_of(make_icosphere(1)), {}), NonFiniteError);
}

TEST(Remesh, WrongStylizedShapeIsAnInputError) {
  Mesh sphere = make_icosphere(1);
  EXPECT_THROW(remesh(sphere, test::positions_of(make_icosphere(2)), {}), InputError);
  EXPECT_THROW(remesh(sphere, test::positions_of(sphere).to(at::kDouble), {}), InputError);
}

TEST(Remesh, OptionsOutOfRangeAreConfigErrors) {
  RemeshOptions o;
  o.alpha = 1.f;
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.beta = 0.9f;  // the flat rule needs beta > 1
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.max_normal_change_degrees = 120.f;
  EXPECT_THROW(validate(o), ConfigError);
  EXPECT_NO_THROW(validate(RemeshOptions{}));
}

TEST(Remesh, CarryOverAveragesTheParentsTargets) {
  Mesh sphere = make_icosphere(3);
  const at::Tensor stylized = test::bumpy_positions(sphere, 0.05f, 0.25f);
  TargetLengths targets = target_lengths(compute_density(sphere, stylized), 0.25f);
  std::map<VertexId, float> before;
  for (std::size_t i = 0; i < targets.ids.size(); ++i) before[targets.ids[i]] = targets.lengths[i];
  const RemeshReport report = remesh(sphere, stylized, only(true, false, false));
  carry_over(targets, report);
  ASSERT_EQ(targets.ids.size(), before.size() + report.splits.size());
  std::map<VertexId, float> after;
  for (std::size_t i = 0; i < targets.ids.size(); ++i) after[targets.ids[i]] = targets.lengths[i];
  for (const auto& s : report.splits) {
    EXPECT_FLOAT_EQ(after.at(s.id), 0.5f * (before.at(s.parents[0]) + before.at(s.parents[1])));
  }
}

}  // namespace
}  // namespace r3m
