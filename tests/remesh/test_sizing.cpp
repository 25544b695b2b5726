// The target-length rule: the sizing field, the vertex budget and the passes
// that follow it.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "r3m/core/errors.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "r3m/remesh/quality.h"
#include "r3m/remesh/remesh.h"
#include "r3m/remesh/sizing.h"
#include "remesh_test_util.h"

namespace r3m {
namespace {

double mean(const std::vector<float>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }

double mean_edge_length(const Mesh& mesh) {
  double sum = 0;
  for (auto e : mesh.tri().edges()) sum += mesh.tri().calc_edge_length(e);
  return sum / static_cast<double>(mesh.n_edges());
}

TEST(Sizing, SphereCurvatureIsOneOverTheRadiusAndTargetsAreUniform) {
  const Mesh sphere = make_icosphere(4, 2.f);
  const SizingField field = compute_sizing(sphere, test::positions_of(sphere), sphere.n_vertices());
  ASSERT_EQ(field.curvature.size(), sphere.n_vertices());
  for (float k : field.curvature) EXPECT_NEAR(k, 0.5f, 0.05f);
  const auto [lo, hi] = std::minmax_element(field.target_length.begin(), field.target_length.end());
  EXPECT_LT(*hi / *lo, 1.1f);
  // Asked for the count it has, a uniform mesh's targets are its own edges.
  EXPECT_NEAR(mean(field.target_length), mean_edge_length(sphere), 0.15 * mean_edge_length(sphere));
  // Four times the vertices: half the length.
  const SizingField finer = compute_sizing(sphere, test::positions_of(sphere), 4 * sphere.n_vertices());
  EXPECT_NEAR(mean(finer.target_length), 0.5 * mean(field.target_length), 1e-3 * mean(field.target_length));
}

TEST(Sizing, BentRegionsGetShorterTargets) {
  const Mesh sphere = make_icosphere(3);
  const at::Tensor bumpy = test::bumpy_positions(sphere, 0.05f, 0.25f);  // bumps on the cap y > 0.25 only
  const SizingField field = compute_sizing(sphere, bumpy, sphere.n_vertices());
  const at::Tensor p = test::positions_of(sphere);
  double cap = 0, rest = 0, cap_kappa = 0, rest_kappa = 0;
  int n_cap = 0, n_rest = 0;
  for (int64_t i = 0; i < p.size(0); ++i) {
    const bool on_cap = p[i][1].item<float>() > 0.3f;
    (on_cap ? cap : rest) += field.target_length[i];
    (on_cap ? cap_kappa : rest_kappa) += field.curvature[i];
    (on_cap ? n_cap : n_rest) += 1;
  }
  // Measured: curvature 2.9 on the cap vs the sphere's 1/R = 2, targets 11 % shorter.
  EXPECT_GT(cap_kappa / n_cap, 1.3 * rest_kappa / n_rest);
  EXPECT_LT(cap / n_cap, 0.95 * rest / n_rest);
}

// h = c / (kappa + floor)^exponent: the spread of log h is proportional to
// the exponent, and exponent 0 is uniform.
TEST(Sizing, ExponentScalesTheAdaptivity) {
  const Mesh sphere = make_icosphere(3);
  const at::Tensor bumpy = test::bumpy_positions(sphere, 0.05f, 0.25f);
  auto log_spread = [&](float exponent) {
    SizingOptions o;
    o.exponent = exponent;
    o.min_length = 0.f;
    const SizingField field = compute_sizing(sphere, bumpy, sphere.n_vertices(), o);
    const auto [lo, hi] = std::minmax_element(field.target_length.begin(), field.target_length.end());
    return std::log(*hi / *lo);
  };
  EXPECT_NEAR(log_spread(0.f), 0.0, 1e-6);
  const double half = log_spread(0.5f);
  EXPECT_GT(half, 0.1);
  EXPECT_NEAR(log_spread(1.f), 2 * half, 1e-3 * half);
  EXPECT_NEAR(log_spread(1.f / 3), 2 * half / 3, 1e-3 * half);
}

// Where the stylized surface bends as the base does, input-relative targets
// are the input's spacing times one scale: twice the spacing, twice the
// target (the 1:4 subdivision keeps the input's spacing the same way).
TEST(Sizing, InputRelativeTargetsFollowTheInputsSpacing) {
  const Mesh sphere = make_icosphere(3);
  const at::Tensor p = test::positions_of(sphere);
  InputSpacing spacing = input_spacing(sphere);
  ASSERT_EQ(spacing.ids.size(), sphere.n_vertices());
  EXPECT_NEAR(mean(spacing.lengths), mean_edge_length(sphere), 0.05 * mean_edge_length(sphere));
  for (std::size_t i = 0; i < spacing.ids.size(); ++i) {
    if (p[static_cast<int64_t>(spacing.ids[i])][1].item<float>() > 0.3f) spacing.lengths[i] *= 2.f;
  }
  SizingOptions o;
  o.min_length = 0.f;
  o.input_relative = true;
  const SizingField field = compute_sizing(sphere, p, sphere.n_vertices(), o, &spacing);
  const double scale = field.target_length[0] / spacing.lengths[0];
  for (std::size_t i = 0; i < field.ids.size(); ++i) {
    ASSERT_EQ(field.ids[i], spacing.ids[i]);
    EXPECT_NEAR(field.target_length[i] / spacing.lengths[i], scale, 1e-4 * scale);
  }
  const SizingField finer = compute_sizing(sphere, p, 4 * sphere.n_vertices(), o, &spacing);
  EXPECT_NEAR(finer.target_length[0], 0.5 * field.target_length[0], 1e-4 * field.target_length[0]);
  // Switched off (the default), or without a spacing (a static pass), the
  // targets are absolute.
  SizingOptions absolute_options = o;
  absolute_options.input_relative = false;
  const std::vector<float> absolute = compute_sizing(sphere, p, sphere.n_vertices(), absolute_options).target_length;
  EXPECT_EQ(compute_sizing(sphere, p, sphere.n_vertices(), o).target_length, absolute);
  EXPECT_EQ(compute_sizing(sphere, p, sphere.n_vertices(), absolute_options, &spacing).target_length, absolute);
  EXPECT_GT(std::abs(field.target_length[0] - absolute[0]), 1e-3 * absolute[0]);
}

// Bumps the stylization adds on a smooth base shorten the targets there.
TEST(Sizing, InputRelativeTargetsShortenWhereTheStylizationBendsMore) {
  const Mesh sphere = make_icosphere(3);
  const at::Tensor bumpy = test::bumpy_positions(sphere, 0.05f, 0.25f);  // bumps on the cap y > 0.25 only
  const InputSpacing spacing = input_spacing(sphere);
  SizingOptions o;
  o.input_relative = true;
  const SizingField field = compute_sizing(sphere, bumpy, sphere.n_vertices(), o, &spacing);
  const at::Tensor p = test::positions_of(sphere);
  double cap = 0, rest = 0;
  int n_cap = 0, n_rest = 0;
  for (int64_t i = 0; i < p.size(0); ++i) {
    const bool on_cap = p[i][1].item<float>() > 0.3f;
    (on_cap ? cap : rest) += field.target_length[i] / spacing.lengths[i];
    (on_cap ? n_cap : n_rest) += 1;
  }
  EXPECT_LT(cap / n_cap, 0.95 * rest / n_rest);
}

// A split vertex's spacing is its parents' mean.
TEST(Sizing, SpacingIsCarriedToSplitVertices) {
  InputSpacing spacing{{0, 1, 2}, {1.f, 3.f, 5.f}};
  RemeshReport report;
  report.splits.push_back(SplitRecord{7, {1, 2}});
  report.splits.push_back(SplitRecord{8, {7, 0}});
  carry_over(spacing, report);
  EXPECT_EQ(spacing.ids, (std::vector<VertexId>{0, 1, 2, 7, 8}));
  EXPECT_EQ(spacing.lengths, (std::vector<float>{1.f, 3.f, 5.f, 4.f, 2.5f}));
}

TEST(Sizing, BadOptionsAreConfigErrors) {
  const Mesh sphere = make_icosphere(1);
  SizingOptions o;
  o.curvature_floor = 0.f;
  EXPECT_THROW(compute_sizing(sphere, test::positions_of(sphere), 10, o), ConfigError);
  o = {};
  o.min_length = 1.f;
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.exponent = -0.5f;
  EXPECT_THROW(validate(o), ConfigError);
  EXPECT_NO_THROW(validate(SizingOptions{}));
}

TEST(VertexBudget, IsAMultipleOfTheInputCappedByMaxVertices) {
  RemeshOptions o;
  o.budget_factor = 3.5f;
  EXPECT_EQ(vertex_budget(300, o), 1050u);
  o.max_vertices = 1000;
  EXPECT_EQ(vertex_budget(300, o), 1000u);
  // The default spends no more than a 1:4 subdivision: V + E = 4V - 6 on a
  // closed mesh, less on an open one (a 300-vertex disc with 40 boundary
  // edges has 300 + 857 = 1157).
  EXPECT_LE(vertex_budget(300, RemeshOptions{}), 4u * 300u - 6u);
  EXPECT_GE(vertex_budget(300, RemeshOptions{}), 1150u);
  EXPECT_EQ(vertex_budget(300, RemeshOptions{}, 894), 1180u);   // 3.95 / 4 x 1194
  EXPECT_EQ(vertex_budget(300, RemeshOptions{}, 857), 1143u);   // 3.95 / 4 x 1157
  EXPECT_EQ(pass_target_vertices(1100, 300, RemeshOptions{}, 857), 1143u);
  // A larger factor still buys more: the cap scales with it (a cube, 8 + 18).
  o = {};
  o.budget_factor = 8.f;
  EXPECT_EQ(vertex_budget(8, o, 18), 52u);
  o = {};
  o.budget_factor = 3.5f;
  o.growth_per_pass = 0.25f;
  EXPECT_EQ(pass_target_vertices(300, 300, o), 375u);   // grows by a quarter
  EXPECT_EQ(pass_target_vertices(1000, 300, o), 1050u); // then stops at the budget
  EXPECT_EQ(pass_target_vertices(1100, 300, o), 1050u); // over it: only collapses
}

TEST(VertexBudget, OptionsOutOfRangeAreConfigErrorsNamingTheField) {
  auto message = [](RemeshOptions o) {
    try {
      validate(o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  RemeshOptions o;
  o.budget_factor = 0.5f;
  EXPECT_NE(message(o).find("budget_factor"), std::string::npos);
  o = {};
  o.growth_per_pass = 0.f;
  EXPECT_NE(message(o).find("growth_per_pass"), std::string::npos);
  o = {};
  o.split_length_factor = 1.f;
  EXPECT_NE(message(o).find("split_length_factor"), std::string::npos);
  o = {};
  o.collapse_short_factor = 1.f;
  EXPECT_NE(message(o).find("collapse_short_factor"), std::string::npos);
  o = {};
  o.max_collapse_fraction = 2.f;
  EXPECT_NE(message(o).find("max_collapse_fraction"), std::string::npos);
  o = {};
  o.sizing.curvature_floor = -1.f;
  EXPECT_NE(message(o).find("curvature_floor"), std::string::npos);
  o = {};
  o.crease_degrees = 0.f;
  EXPECT_NE(message(o).find("crease_degrees"), std::string::npos);
}

// Passes on a static bumpy sphere: growth per pass, the budget, and where
// the new vertices go.
TEST(TargetLengthPass, SplitsWhereTheSurfaceBendsAndStopsAtTheBudget) {
  Mesh sphere = make_icosphere(2);  // 162 vertices
  const std::size_t input = sphere.n_vertices();
  RemeshOptions o;
  // Progressive bisection: 25 % per pass leaves the sizing field a choice
  // (the default spends the budget in one red-green pass, nearly uniform).
  o.growth_per_pass = 0.25f;
  o.red_green = false;
  std::size_t cap_splits = 0, all_splits = 0;
  for (int pass = 0; pass < 12; ++pass) {
    SCOPED_TRACE("pass " + std::to_string(pass));
    const std::size_t before = sphere.n_vertices();
    const RemeshReport r = remesh(sphere, test::bumpy_positions(sphere, 0.05f, 0.25f), o, input);
    EXPECT_LE(r.vertices_after, r.target_vertices);
    EXPECT_LE(r.target_vertices, vertex_budget(input, o));
    EXPECT_LE(r.collapses.size(), static_cast<std::size_t>(o.max_collapse_fraction * before));
    for (const SplitRecord& s : r.splits) cap_splits += s.position[1] > 0.2f;
    all_splits += r.splits.size();
    const MeshStats stats = compute_stats(sphere);
    ASSERT_TRUE(stats.manifold);
    ASSERT_EQ(stats.euler, 2);
  }
  // The budget fills (within one pass's rounding) and no further.
  EXPECT_LE(sphere.n_vertices(), vertex_budget(input, o));
  EXPECT_GE(sphere.n_vertices(), vertex_budget(input, o) * 9 / 10);
  // The bumpy cap gets more splits than its share of the area: y > 0.2 is
  // 40 % of the sphere (a zone's area is 2 pi R height). Measured 47 %.
  EXPECT_GT(static_cast<double>(cap_splits), 0.42 * static_cast<double>(all_splits));
}

TEST(TargetLengthPass, RelocationKeepsAnglesAtLeastAsLargeAsMidpointSplits) {
  auto smallest_angle_after_passes = [](bool relocate) {
    Mesh sphere = make_icosphere(2);
    const std::size_t input = sphere.n_vertices();
    RemeshOptions o;
    o.relocate = relocate;
    o.growth_per_pass = 0.25f;  // bisection over passes: relocation's case
    o.red_green = false;
    // With the flips that repair valence (off by default in runs). Split-only,
    // relocation costs the smallest angle here (9.3 -> 7.7 degrees after six
    // passes) but gains normal consistency in runs (docs/method.md).
    o.flip = true;
    for (int pass = 0; pass < 6; ++pass) remesh(sphere, test::bumpy_positions(sphere, 0.05f, 0.25f), o, input);
    return min_angle_degrees(sphere.tri());
  };
  const double midpoint = smallest_angle_after_passes(false), relocated = smallest_angle_after_passes(true);
  EXPECT_GE(relocated, midpoint) << "smallest angle " << midpoint << " -> " << relocated;
}

// A cube's vertex normals average each corner over three faces, so the
// sizing field gives its bent edges and its flat face diagonals the same
// target, and the diagonals, longer, would be split first. Creases go first,
// and their new vertices stay on the crease.
TEST(TargetLengthPass, ACubeSplitsItsCreasesBeforeItsFaceDiagonals) {
  auto first_pass = [](float crease_degrees) {
    Mesh cube = make_cube();
    RemeshOptions o;
    o.crease_degrees = crease_degrees;
    o.growth_per_pass = 0.25f;  // two splits: which edges go first
    o.red_green = false;
    const RemeshReport r = remesh(cube, test::positions_of(cube), o);
    EXPECT_EQ(r.splits.size(), 2u);  // 8 vertices grown by a quarter
    int on_creases = 0;
    for (const SplitRecord& s : r.splits) {
      // A cube edge's midpoint has two coordinates at +-1/2 of the unit box;
      // a face diagonal's only one.
      int on_faces = 0;
      for (int axis = 0; axis < 3; ++axis) on_faces += std::abs(std::abs(s.position[axis]) - 0.5f) < 1e-4f;
      on_creases += on_faces == 2;
    }
    return on_creases;
  };
  EXPECT_EQ(first_pass(60.f), 2);
  EXPECT_EQ(first_pass(180.f), 0);
}

TEST(Creases, ACubeHasTwelveASphereNone) {
  EXPECT_EQ(find_creases(make_cube(), 60.f).size(), 12u);
  EXPECT_TRUE(find_creases(make_cube(), 180.f).empty());
  EXPECT_TRUE(find_creases(make_icosphere(2), 60.f).empty());
  // An icosahedron's faces meet 41.8 degrees apart: no crease at 60; at 30
  // each face is a facet bounded by creases, so all 30 edges are.
  EXPECT_TRUE(find_creases(make_icosphere(0), 60.f).empty());
  EXPECT_EQ(find_creases(make_icosphere(0), 30.f).size(), 30u);
}

TEST(Creases, ASplitCreaseBecomesItsTwoHalves) {
  Mesh cube = make_cube();
  CreaseEdges creases = find_creases(cube, 60.f);
  RemeshOptions o;
  o.growth_per_pass = 4.f;  // room for all twelve in one pass
  const RemeshReport r = remesh(cube, test::positions_of(cube), o, 0, 0, &creases);
  carry_over(creases, r);
  // The default pass splits all twelve creases and some face diagonals.
  const auto on_crease =
      std::count_if(r.splits.begin(), r.splits.end(), [](const SplitRecord& s) { return s.on_crease; });
  EXPECT_EQ(on_crease, 12);
  EXPECT_EQ(creases.size(), 24u);
  for (const SplitRecord& s : r.splits) {
    if (!s.on_crease) continue;
    EXPECT_EQ(creases.count(crease_key(s.parents[0], s.parents[1])), 0u);
    EXPECT_EQ(creases.count(crease_key(s.parents[0], s.id)), 1u);
    EXPECT_EQ(creases.count(crease_key(s.id, s.parents[1])), 1u);
  }
}

// Where the targets ask for uniform refinement, red-green refinement is the
// 1:4 subdivision: every face splits on its three edges into four similar
// triangles, so new vertices have valence 6 and no angle shrinks; plain
// bisection leaves the new vertices at valence 4 and halves angles.
TEST(TargetLengthPass, RedGreenAtAFullBudgetIsTheOneToFourSubdivision) {
  auto one_pass = [](bool red_green) {
    Mesh sphere = make_icosphere(1);  // 42 vertices, 120 edges, 80 faces
    RemeshOptions o;
    o.red_green = red_green;
    o.budget_factor = 4.f;  // V + E = 162
    o.growth_per_pass = 4.f;
    const RemeshReport r = remesh(sphere, test::positions_of(sphere), o);
    return std::make_pair(std::move(sphere), r);
  };
  const double input_angle = min_angle_degrees(make_icosphere(1).tri());
  const auto [red, red_report] = one_pass(true);
  EXPECT_EQ(red_report.splits.size(), 120u);
  EXPECT_EQ(red.n_faces(), 320u);
  const auto& tri = red.tri();
  const auto valence = [&](VertexId id) {
    for (auto v : tri.vertices()) {
      if (red.id(v) == id) return tri.valence(v);
    }
    return 0u;
  };
  for (const SplitRecord& s : red_report.splits) EXPECT_EQ(valence(s.id), 6u);
  EXPECT_NEAR(min_angle_degrees(tri), input_angle, 1e-3);
  for (const SplitRecord& s : red_report.splits) {  // midpoints, not relocated
    const auto points = test::points_by_id(red);
    const Vec3 mid = (points.at(s.parents[0]) + points.at(s.parents[1])) * 0.5f;
    EXPECT_LT((points.at(s.id) - mid).norm(), 1e-6f);
    break;
  }
  const auto [bisected, bisected_report] = one_pass(false);
  EXPECT_EQ(bisected_report.splits.size(), 120u);
  EXPECT_LT(min_angle_degrees(bisected.tri()), input_angle - 5.0);
}

// With a local style and a budget spent over passes, red-green passes stay
// manifold and refine the bumpy cap more than its share, as bisection does.
TEST(TargetLengthPass, RedGreenRefinesWhereTheSurfaceBends) {
  Mesh sphere = make_icosphere(2);
  const std::size_t input = sphere.n_vertices();
  RemeshOptions o;
  o.red_green = true;
  o.growth_per_pass = 0.25f;
  std::size_t cap_splits = 0, all_splits = 0;
  for (int pass = 0; pass < 12; ++pass) {
    const RemeshReport r = remesh(sphere, test::bumpy_positions(sphere, 0.05f, 0.25f), o, input);
    EXPECT_LE(r.vertices_after, r.target_vertices);
    for (const SplitRecord& s : r.splits) cap_splits += s.position[1] > 0.2f;
    all_splits += r.splits.size();
    const MeshStats stats = compute_stats(sphere);
    ASSERT_TRUE(stats.manifold);
    ASSERT_EQ(stats.euler, 2);
  }
  EXPECT_GE(sphere.n_vertices(), vertex_budget(input, o) * 9 / 10);
  EXPECT_GT(static_cast<double>(cap_splits), 0.42 * static_cast<double>(all_splits));
}

TEST(TargetLengthPass, AUniformStaticMeshAtItsBudgetIsLeftAlone) {
  Mesh sphere = make_icosphere(3);
  RemeshOptions o;
  o.budget_factor = 1.f;  // budget = the input: nothing to add
  o.flip = false;
  const RemeshReport r = remesh(sphere, test::positions_of(sphere), o);
  EXPECT_TRUE(r.splits.empty());
  EXPECT_LE(r.collapses.size(), 1u);
}

}  // namespace
}  // namespace r3m
