// Surface continuation (continuation.h) with a style field given as a
// function: nothing moves where the surface is the base itself, and a
// split vertex lands where its parents' stylized surface was.
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include <cmath>

#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/remesh/continuation.h"
#include "remesh_test_util.h"

namespace r3m {
namespace {

// A pass on a level-2 icosphere whose stylized surface bulges on one cap:
// the splits continuation acts on.
struct SplitSphere {
  Mesh input = make_icosphere(2);
  Mesh base = input;
  RemeshReport report;
  SplitSphere() { report = remesh(base, test::bumpy_positions(input, 0.05f, 0.2f)); }
};

TEST(Continuation, WhereTheSurfaceIsTheBaseNothingMoves) {
  SplitSphere s;
  ASSERT_FALSE(s.report.splits.empty());
  const PositionsById before = positions_by_id(s.input, test::positions_of(s.input));
  Mesh moved = s.base;
  continue_stylized_surface(moved, s.report, before,
                            [](const at::Tensor& positions, const at::Tensor&) { return positions.clone(); });
  EXPECT_LT((to_tensors(moved).vertices - to_tensors(s.base).vertices).abs().max().item<float>(), 1e-6f);
}

TEST(Continuation, ASplitVertexLandsWhereItsParentsStylizedSurfaceWas) {
  SplitSphere s;
  ASSERT_FALSE(s.report.splits.empty());
  // M^S: the base displaced along x by a wave, which a midpoint does not
  // average (its slope, 0.2 at most, sets how fast the fixed point converges).
  const auto styled = [](const at::Tensor& p) {
    return p + at::stack({0.02 * at::sin(10 * p.select(1, 0)), at::zeros_like(p.select(1, 0)),
                          at::zeros_like(p.select(1, 0))},
                         1);
  };
  const auto stylize_at = [&styled](const at::Tensor& positions, const at::Tensor&) { return styled(positions); };
  const PositionsById before = positions_by_id(s.input, styled(test::positions_of(s.input)));
  const auto styled_point = [&styled](const Vec3& p) {
    const at::Tensor q = styled(at::tensor({p[0], p[1], p[2]}, at::kFloat).view({1, 3}));
    return Vec3(q[0][0].item<float>(), q[0][1].item<float>(), q[0][2].item<float>());
  };
  Mesh moved = s.base;
  continue_stylized_surface(moved, s.report, before, stylize_at);
  const auto after = test::points_by_id(moved), start = test::points_by_id(s.base);
  double worst_before = 0, worst_after = 0;
  for (const SplitRecord& split : s.report.splits) {
    const auto& a = before.of.at(split.parents[0]);
    const auto& b = before.of.at(split.parents[1]);
    const Vec3 goal = (a.second + b.second) * 0.5f + (split.position - (a.first + b.first) * 0.5f);
    worst_before = std::max<double>(worst_before, (styled_point(start.at(split.id)) - goal).norm());
    worst_after = std::max<double>(worst_after, (styled_point(after.at(split.id)) - goal).norm());
  }
  EXPECT_GT(worst_before, 1e-3) << "the split positions are off the stylized surface to begin with";
  EXPECT_LT(worst_after, 0.05 * worst_before);
}

}  // namespace
}  // namespace r3m
