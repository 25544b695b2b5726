// Density field (Eq. 10-14 as decided in METHOD-NOTES): l_p, c_p, K_p, Kbar/K, targets.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "r3m/core/errors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/remesh/density.h"
#include "remesh_test_util.h"

namespace r3m {
namespace {

// l_p by circulators, independent of the edge-sweep implementation.
double brute_mean_length(const TriMesh& tri, TriMesh::VertexHandle v) {
  double sum = 0.0;
  int count = 0;
  for (auto w : tri.vv_range(v)) {
    sum += (tri.point(v) - tri.point(w)).norm();
    ++count;
  }
  return sum / count;
}

TEST(Density, MeanLengthIsTheMeanOneRingDistance) {
  const Mesh cube = make_cube(2.f);
  const DensityField field = compute_density(cube, test::positions_of(cube));
  ASSERT_EQ(field.mean_length.size(), 8u);
  for (auto v : cube.tri().vertices()) {
    EXPECT_NEAR(field.mean_length[v.idx()], brute_mean_length(cube.tri(), v), 1e-5);
    // Cube edges are 2 or 2 sqrt(2) long, so the mean lies between.
    EXPECT_GE(field.mean_length[v.idx()], 2.f - 1e-5f);
    EXPECT_LE(field.mean_length[v.idx()], 2.f * std::sqrt(2.f) + 1e-5f);
  }
}

TEST(Density, RatioIsMeanCurvatureOverLocalCurvature) {
  const Mesh sphere = make_icosphere(2);
  DensityOptions options;
  options.smoothing_sweeps = 1;
  const DensityField field = compute_density(sphere, test::positions_of(sphere), options);
  double c_mean = 0.0, k_mean = 0.0;
  for (float c : field.curvature) c_mean += c;
  c_mean /= field.curvature.size();
  for (std::size_t i = 0; i < field.ratio.size(); ++i) {
    k_mean += field.complexity[i];
    EXPECT_NEAR(field.complexity[i], field.curvature[i] / c_mean, 1e-5);
    EXPECT_NEAR(field.ratio[i] * field.complexity[i], field.mean_complexity, 1e-5);
  }
  EXPECT_NEAR(k_mean / field.ratio.size(), 1.0, 1e-5);
  EXPECT_NEAR(field.mean_complexity, 1.f, 1e-5f);
}

TEST(Density, PullingOneVertexOutRaisesItsCurvature) {
  const Mesh sphere = make_icosphere(2);
  at::Tensor p = test::positions_of(sphere);
  p.data_ptr<float>()[3 * 7 + 1] *= 1.3f;  // vertex 7 moves outwards along y
  DensityOptions options;
  options.smoothing_sweeps = 0;
  const DensityField field = compute_density(sphere, p, options);
  for (std::size_t i = 0; i < field.ratio.size(); ++i) {
    if (i != 7) {
      EXPECT_GT(field.ratio[i], field.ratio[7]) << "vertex " << i;
    }
  }
  EXPECT_LT(field.ratio[7], 0.5f);
}

TEST(Density, FlatInteriorHasInfiniteRatioAndStraightBoundaryZeroCurvature) {
  const Mesh grid = test::make_grid(4);
  DensityOptions options;
  options.smoothing_sweeps = 0;
  const DensityField field = compute_density(grid, test::positions_of(grid), options);
  const auto& tri = grid.tri();
  for (auto v : tri.vertices()) {
    const Vec3 p = tri.point(v);
    const bool corner = (p[0] == 0.f || p[0] == 4.f) && (p[1] == 0.f || p[1] == 4.f);
    if (corner) {
      EXPECT_GT(field.curvature[v.idx()], 0.f);
    } else {
      // Interior and straight-boundary vertices: flat.
      EXPECT_EQ(field.curvature[v.idx()], 0.f) << p;
      EXPECT_TRUE(std::isinf(field.ratio[v.idx()]));
    }
  }
}

TEST(Density, SmoothingSpreadsCurvatureToTheOneRing) {
  const Mesh grid = test::make_grid(6);
  at::Tensor p = test::positions_of(grid);
  const int centre = 3 * 7 + 3;
  p.data_ptr<float>()[3 * centre + 2] = 1.f;
  DensityOptions raw, smooth;
  raw.smoothing_sweeps = 0;
  smooth.smoothing_sweeps = 1;
  const DensityField a = compute_density(grid, p, raw), b = compute_density(grid, p, smooth);
  const TriMesh::VertexHandle c(centre);
  EXPECT_LT(b.curvature[centre], a.curvature[centre]);
  for (auto w : grid.tri().vv_range(c)) EXPECT_GT(b.curvature[w.idx()], 0.f);
}

TEST(Density, TargetsAreClampedBetweenKappaMinAndOne) {
  const Mesh sphere = make_icosphere(2);
  const DensityField field = compute_density(sphere, test::bumpy_positions(sphere, 0.05f, 0.2f));
  const TargetLengths targets = target_lengths(field, 0.25f);
  ASSERT_EQ(targets.ids, field.ids);
  bool some_shrunk = false;
  for (std::size_t i = 0; i < targets.lengths.size(); ++i) {
    const float l = field.mean_length[i];
    EXPECT_LE(targets.lengths[i], l + 1e-7f);
    EXPECT_GE(targets.lengths[i], 0.25f * l - 1e-7f);
    if (field.ratio[i] >= 1.f) {
      EXPECT_FLOAT_EQ(targets.lengths[i], l);
    }
    if (field.ratio[i] < 1.f) {
      EXPECT_NEAR(targets.lengths[i], l * std::max(field.ratio[i], 0.25f), 1e-6);
      some_shrunk = true;
    }
  }
  EXPECT_TRUE(some_shrunk);
}

TEST(Density, BadInputIsRejectedWithTypedErrors) {
  const Mesh cube = make_cube();
  at::Tensor p = test::positions_of(cube);
  EXPECT_THROW(compute_density(cube, p.slice(0, 0, 7)), InputError);
  EXPECT_THROW(compute_density(cube, p.to(at::kDouble)), InputError);
  EXPECT_THROW(compute_density(cube, at::Tensor()), InputError);
  p.data_ptr<float>()[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(compute_density(cube, p), NonFiniteError);
  DensityOptions bad;
  bad.kappa_min = 0.f;
  EXPECT_THROW(compute_density(cube, test::positions_of(cube), bad), ConfigError);
  EXPECT_THROW(target_lengths(DensityField{}, 1.5f), ConfigError);
}

TEST(Density, EmptyMeshGivesAnEmptyField) {
  const Mesh empty;
  const DensityField field = compute_density(empty, test::positions_of(empty));
  EXPECT_TRUE(field.ratio.empty());
  EXPECT_TRUE(target_lengths(field, 0.25f).ids.empty());
}

}  // namespace
}  // namespace r3m
