// E_a (Eq. 9, 10, 15): values, id matching, and gradients against finite differences.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <set>

#include "r3m/core/errors.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/remesh/density_energy.h"
#include "remesh_test_util.h"

namespace r3m {
namespace {

// Prior targets from slightly different positions, with every third id
// missing, so that matching is exercised.
TargetLengths partial_prior(const Mesh& mesh, float noise_seed) {
  at::Tensor prior_positions = test::positions_of(mesh);
  torch::manual_seed(static_cast<uint64_t>(noise_seed));
  prior_positions += 0.02 * torch::randn_like(prior_positions);
  const TargetLengths full = target_lengths(compute_density(mesh, prior_positions), 0.25f);
  TargetLengths partial;
  for (std::size_t i = 0; i < full.ids.size(); ++i) {
    if (i % 3 == 0) continue;
    partial.ids.push_back(full.ids[i]);
    partial.lengths.push_back(full.lengths[i]);
  }
  return partial;
}

TEST(DensityEnergy, EdgeRowsListEachEdgeOnce) {
  const Mesh sphere = make_icosphere(1);
  const at::Tensor edges = edge_rows(sphere);
  ASSERT_EQ(edges.size(0), static_cast<int64_t>(sphere.n_edges()));
  std::set<std::pair<int64_t, int64_t>> seen;
  auto acc = edges.accessor<int64_t, 2>();
  for (int64_t e = 0; e < edges.size(0); ++e) {
    const auto key = std::minmax(acc[e][0], acc[e][1]);
    EXPECT_TRUE(seen.insert(key).second);
  }
}

TEST(DensityEnergy, OneRingLengthMatchesTheDensityField) {
  const Mesh sphere = make_icosphere(2);
  const at::Tensor p = test::bumpy_positions(sphere, 0.03f, 0.f);
  const at::Tensor l = one_ring_mean_length(p, edge_rows(sphere));
  const DensityField field = compute_density(sphere, p);
  for (std::size_t i = 0; i < field.mean_length.size(); ++i) {
    EXPECT_NEAR(l[static_cast<int64_t>(i)].item<float>(), field.mean_length[i], 1e-6);
  }
}

TEST(DensityEnergy, ValueIsTheRootMeanSquareOfTheMatchedRelativeErrors) {
  const Mesh sphere = make_icosphere(2);
  const at::Tensor p = test::positions_of(sphere);
  const TargetLengths prior = partial_prior(sphere, 3.f);
  const MeshTensors t = to_tensors(sphere);
  const MatchedTargets matched = match_targets(t.ids, prior);
  ASSERT_EQ(matched.rows.numel(), static_cast<int64_t>(prior.ids.size()));
  const DensityField field = compute_density(sphere, p);
  std::map<VertexId, float> target_of;
  for (std::size_t i = 0; i < prior.ids.size(); ++i) target_of[prior.ids[i]] = prior.lengths[i];
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < field.ids.size(); ++i) {
    const auto it = target_of.find(field.ids[i]);
    if (it != target_of.end()) sum_sq += std::pow((field.mean_length[i] - it->second) / it->second, 2);
  }
  const double expected = 7.0 * std::sqrt(sum_sq / static_cast<double>(prior.ids.size()));
  const double got = adaptive_density_energy(p, edge_rows(sphere), matched, 7.f).item<double>();
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(got, expected, 1e-5 * expected);
}

TEST(DensityEnergy, IsZeroAtItsTargets) {
  const Mesh sphere = make_icosphere(1);
  const at::Tensor p = test::bumpy_positions(sphere, 0.05f, 0.f);
  const DensityField field = compute_density(sphere, p);
  const TargetLengths exact{field.ids, field.mean_length};
  const MatchedTargets matched = match_targets(to_tensors(sphere).ids, exact);
  EXPECT_NEAR(adaptive_density_energy(p, edge_rows(sphere), matched).item<float>(), 0.f, 1e-5f);
}

TEST(DensityEnergy, GradientMatchesCentralDifferences) {
  const Mesh sphere = make_icosphere(1);
  const MatchedTargets matched = match_targets(to_tensors(sphere).ids, partial_prior(sphere, 5.f));
  const at::Tensor edges = edge_rows(sphere);
  torch::manual_seed(11);
  const at::Tensor base = test::positions_of(sphere).to(torch::kDouble) +
                          0.01 * torch::randn({static_cast<int64_t>(sphere.n_vertices()), 3}, torch::kDouble);
  at::Tensor x = base.clone().requires_grad_(true);
  const at::Tensor energy = adaptive_density_energy(x, edges, matched, 1.f);
  const at::Tensor grad = torch::autograd::grad({energy}, {x})[0];
  ASSERT_GT(grad.abs().max().item<double>(), 0.0);
  const double step = 1e-6;
  auto acc = grad.accessor<double, 2>();
  for (int64_t i = 0; i < base.size(0); ++i) {
    for (int64_t k = 0; k < 3; ++k) {
      at::Tensor plus = base.clone(), minus = base.clone();
      plus[i][k] += step;
      minus[i][k] -= step;
      const double fd = (adaptive_density_energy(plus, edges, matched, 1.f).item<double>() -
                         adaptive_density_energy(minus, edges, matched, 1.f).item<double>()) /
                        (2 * step);
      EXPECT_NEAR(acc[i][k], fd, 1e-7 + 1e-5 * std::abs(fd)) << "vertex " << i << " axis " << k;
    }
  }
}

TEST(DensityEnergy, DoesNotDependOnTheVertexCountOrTheScale) {
  // The same relative error on a 162- and a 2562-vertex sphere, at two scales.
  auto energy_of = [](int level, float scale) {
    Mesh sphere = make_icosphere(level, 0.5f * scale);
    const at::Tensor p = test::positions_of(sphere);
    const DensityField field = compute_density(sphere, p);
    TargetLengths shorter{field.ids, field.mean_length};
    for (float& l : shorter.lengths) l *= 0.8f;
    const MeshTensors t = to_tensors(sphere);
    return adaptive_density_energy(p, edge_rows(sphere), match_targets(t.ids, shorter), 1.f).item<double>();
  };
  const double reference = energy_of(2, 1.f);
  EXPECT_NEAR(reference, 0.25, 1e-4);  // |l - 0.8 l| / (0.8 l)
  EXPECT_NEAR(energy_of(4, 1.f), reference, 1e-4);
  EXPECT_NEAR(energy_of(2, 10.f), reference, 1e-4);
}

TEST(DensityEnergy, TangentialOnlyRemovesTheNormalPartOfTheGradient) {
  const Mesh sphere = make_icosphere(2);
  const at::Tensor p = test::positions_of(sphere).to(at::kDouble).requires_grad_(true);
  const at::Tensor normals = p.detach() / p.detach().norm(2, 1, true);  // a sphere's exact normals
  const at::Tensor projected = tangential_only(p, normals);
  EXPECT_TRUE(at::equal(projected.detach(), p.detach()));
  // A loss that only pushes outwards has no tangential part: zero gradient.
  (projected * normals).sum().backward();
  EXPECT_LT(p.grad().abs().max().item<double>(), 1e-12);
  p.mutable_grad().zero_();
  // A sideways push passes unchanged where it is tangent (the equator, pushed along y).
  const at::Tensor up = at::zeros_like(normals);
  up.select(1, 1).fill_(1.0);
  (tangential_only(p, normals) * up).sum().backward();
  const at::Tensor g = p.grad();
  const at::Tensor expected = up - normals * (up * normals).sum(1, true);
  EXPECT_TRUE(at::allclose(g, expected, 1e-12, 1e-12));
  EXPECT_THROW(tangential_only(p, normals.slice(0, 0, 3)), InputError);
}

TEST(DensityEnergy, EmptySelectionGivesZeroAndZeroGradient) {
  const Mesh sphere = make_icosphere(1);
  TargetLengths elsewhere{{100000, 100001}, {0.1f, 0.2f}};
  const MatchedTargets matched = match_targets(to_tensors(sphere).ids, elsewhere);
  EXPECT_EQ(matched.rows.numel(), 0);
  at::Tensor x = test::positions_of(sphere).requires_grad_(true);
  const at::Tensor energy = adaptive_density_energy(x, edge_rows(sphere), matched);
  EXPECT_EQ(energy.item<float>(), 0.f);
  energy.backward();
  ASSERT_TRUE(x.grad().defined());
  EXPECT_EQ(x.grad().abs().sum().item<float>(), 0.f);
}

TEST(DensityEnergy, BadTensorsAreRejectedByName) {
  const Mesh cube = make_cube();
  const at::Tensor p = test::positions_of(cube);
  const at::Tensor edges = edge_rows(cube);
  EXPECT_THROW(one_ring_mean_length(p.slice(1, 0, 2), edges), InputError);
  EXPECT_THROW(one_ring_mean_length(p, edges.to(torch::kInt)), InputError);
  EXPECT_THROW(one_ring_mean_length(p.slice(0, 0, 4), edges), InputError);
  EXPECT_THROW(match_targets(to_tensors(cube).ids.to(torch::kFloat), TargetLengths{}), InputError);
  try {
    one_ring_mean_length(p, edges.slice(1, 0, 1));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("edges must be int64 [E,2]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace r3m
