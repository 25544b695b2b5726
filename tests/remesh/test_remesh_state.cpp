// The run's remesh state: the push (loss-gradient moments) it observes, the
// activity it reads from them, and what it carries across a pass.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include "r3m/core/errors.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "r3m/remesh/remesh_state.h"
#include "r3m/remesh/sizing.h"
#include "remesh_test_util.h"

namespace r3m {
namespace {

// A gradient of norm `strong` on the vertices with y > 0 and `weak` elsewhere.
at::Tensor half_gradient(const Mesh& mesh, float strong, float weak) {
  const at::Tensor p = test::positions_of(mesh);
  const at::Tensor upper = (p.select(1, 1) > 0).to(at::kFloat).unsqueeze(1);
  const at::Tensor unit = at::full_like(p, 1.f / std::sqrt(3.f));
  return unit * (upper * strong + (1 - upper) * weak);
}

TEST(SurfacePush, FirstObservationIsTheGradientThenAnExponentialMean) {
  const Mesh sphere = make_icosphere(1);
  RemeshState state(sphere, 60.f);
  const at::Tensor ids = to_tensors(sphere).ids;
  state.observe(ids, half_gradient(sphere, 2.f, 2.f), 0.9f);
  EXPECT_NEAR(state.push.second[0].item<float>(), 4.f, 1e-5f);  // no zero bias
  state.observe(ids, half_gradient(sphere, 0.f, 0.f), 0.9f);
  EXPECT_NEAR(state.push.second[0].item<float>(), 3.6f, 1e-5f);
  // Rows in another order are matched by id.
  const at::Tensor reversed = ids.flip(0);
  state.observe(reversed, at::zeros({ids.size(0), 3}), 0.5f);
  EXPECT_NEAR(state.push.second[ids.size(0) - 1].item<float>(), 1.8f, 1e-5f);
  EXPECT_THROW(state.observe(ids, at::zeros({3, 3}), 0.9f), InputError);
  EXPECT_THROW(state.observe(ids, at::zeros({ids.size(0), 3}), 1.f), ConfigError);
}

TEST(SurfacePush, ActivityIsHigherWhereTheLossPushesHarderAndIndependentOfElementSize) {
  const Mesh sphere = make_icosphere(3);
  RemeshState state(sphere, 60.f);
  EXPECT_TRUE(read_surface(sphere, test::positions_of(sphere), state.push, 2).activity.empty());
  state.observe(to_tensors(sphere).ids, half_gradient(sphere, 4.f, 1.f), 0.9f);
  const std::vector<float> a = read_surface(sphere, test::positions_of(sphere), state.push, 0).activity;
  ASSERT_EQ(a.size(), sphere.n_vertices());
  int row = 0;
  double upper = 0, lower = 0;
  int n_upper = 0, n_lower = 0;
  for (auto v : sphere.tri().vertices()) {
    (sphere.tri().point(v)[1] > 0 ? upper : lower) += a[row++];
    (sphere.tri().point(v)[1] > 0 ? n_upper : n_lower) += 1;
  }
  EXPECT_NEAR((upper / n_upper) / (lower / n_lower), 4.0, 0.4);
  // A gradient that grows as sqrt(area) (a uniform residual on uneven
  // elements) reads the same everywhere: refining a region does not raise
  // its own reading.
  const at::Tensor p = test::positions_of(sphere);
  at::Tensor area = at::zeros({p.size(0)});
  for (auto f : sphere.tri().faces()) {
    int c[3], k = 0;
    for (auto v : f.vertices()) c[k++] = v.idx();
    const Vec3 a0 = sphere.tri().point(TriMesh::VertexHandle(c[0]));
    const float third = OpenMesh::cross(sphere.tri().point(TriMesh::VertexHandle(c[1])) - a0,
                                        sphere.tri().point(TriMesh::VertexHandle(c[2])) - a0)
                            .norm() / 6.f;
    for (int i : c) area[i] += third;
  }
  RemeshState uniform(sphere, 60.f);
  uniform.observe(to_tensors(sphere).ids, at::full({p.size(0), 3}, 1.f / std::sqrt(3.f)) * area.sqrt().unsqueeze(1), 0.9f);
  for (float reading : read_surface(sphere, p, uniform.push, 0).activity) EXPECT_NEAR(reading, 1.f, 1e-3f);
}

TEST(SurfacePush, ActiveRegionsGetShorterTargetsAndMoreSplits) {
  const Mesh sphere = make_icosphere(3);
  RemeshState state(sphere, 60.f);
  state.observe(to_tensors(sphere).ids, half_gradient(sphere, 8.f, 1.f), 0.9f);
  const SurfaceReading a = read_surface(sphere, test::positions_of(sphere), state.push, 2);
  const SizingField plain = compute_sizing(sphere, test::positions_of(sphere), sphere.n_vertices());
  const SizingField guided = compute_sizing(sphere, test::positions_of(sphere), sphere.n_vertices(), {}, nullptr, &a);
  int row = 0;
  for (auto v : sphere.tri().vertices()) {
    const float ratio = guided.target_length[row] / plain.target_length[row];
    if (sphere.tri().point(v)[1] > 0.2f) {
      EXPECT_LT(ratio, 1.f) << "row " << row;
    }
    if (sphere.tri().point(v)[1] < -0.2f) {
      EXPECT_GT(ratio, 1.f) << "row " << row;
    }
    ++row;
  }
  // One pass at the defaults: the splits land on the pushed half.
  Mesh base = make_icosphere(3);
  const RemeshReport r = state.pass(base, test::positions_of(base), RemeshOptions{});
  ASSERT_FALSE(r.splits.empty());
  std::size_t upper = 0;
  for (const SplitRecord& s : r.splits) upper += s.position[1] > 0;
  EXPECT_GT(static_cast<double>(upper), 0.8 * static_cast<double>(r.splits.size()));
  // The push is carried to the split vertices (their parents' mean), so the next reading has a row for each.
  EXPECT_EQ(state.push.ids.size(0), static_cast<int64_t>(base.n_vertices()));
  EXPECT_EQ(read_surface(base, test::positions_of(base), state.push, 2).activity.size(), base.n_vertices());
  EXPECT_TRUE(compute_stats(base).manifold);
}

TEST(SurfacePush, PersistenceIsOneForASteadyPushAndLowForNoise) {
  const Mesh sphere = make_icosphere(2);
  const at::Tensor ids = to_tensors(sphere).ids;
  RemeshState steady(sphere, 60.f), noisy(sphere, 60.f);
  at::manual_seed(3);
  for (int i = 0; i < 60; ++i) {
    steady.observe(ids, half_gradient(sphere, 1.f, 1.f), 0.9f);
    noisy.observe(ids, at::randn({ids.size(0), 3}), 0.9f);
  }
  const at::Tensor p = test::positions_of(sphere);
  for (float x : read_surface(sphere, p, steady.push, 0).persistence) EXPECT_NEAR(x, 1.f, 1e-4f);
  double mean = 0;
  const std::vector<float> noise = read_surface(sphere, p, noisy.push, 0).persistence;
  for (float x : noise) mean += x / noise.size();
  EXPECT_NEAR(mean, 0.23, 0.06);  // sqrt((1 - 0.9) / (1 + 0.9)), about
  // A noisy push is settled: the pass splits nothing, however bent the surface.
  Mesh base = make_icosphere(2);
  EXPECT_TRUE(noisy.pass(base, test::bumpy_positions(base, 0.05f, 0.25f), RemeshOptions{}).splits.empty());
}

TEST(SurfacePush, WhereTheLossPushesNowhereNothingIsSplit) {
  // A target the mesh already matches gives a zero gradient everywhere.
  Mesh sphere = make_icosphere(2);
  RemeshState state(sphere, 60.f);
  const at::Tensor ids = to_tensors(sphere).ids;
  const at::Tensor bent = test::bumpy_positions(sphere, 0.05f, 0.25f);
  state.observe(ids, at::zeros({ids.size(0), 3}), 0.9f);
  EXPECT_TRUE(state.pass(sphere, bent, RemeshOptions{}).splits.empty());
  for (int i = 0; i < 30; ++i) state.observe(ids, half_gradient(sphere, 1.f, 1.f), 0.9f);  // a steady push: the bends split
  EXPECT_FALSE(state.pass(sphere, bent, RemeshOptions{}).splits.empty());
}

}  // namespace
}  // namespace r3m
