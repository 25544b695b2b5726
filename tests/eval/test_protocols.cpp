// The remeshing protocols' meshes: the uneven decimation and the half-bumpy sphere.
#include <gtest/gtest.h>

#include "r3m/core/errors.h"
#include "r3m/eval/coarsen.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/normalize.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "../common/shared_data.h"

namespace r3m {
namespace {

using testing::kData;

// Vertices below and above the box centre in x.
std::pair<std::size_t, std::size_t> halves(const Mesh& m) {
  const BoundingBox box = bounding_box(m);
  const float centre = 0.5f * (box.min[0] + box.max[0]);
  std::size_t low = 0, high = 0;
  for (auto v : m.tri().vertices()) (m.tri().point(v)[0] < centre ? low : high) += 1;
  return {low, high};
}

TEST(DecimateUnevenly, KeepsOneHalfDenseAndCoarsensTheOther) {
  const Mesh vase = load_mesh(kData + "/meshes/vase.obj").mesh;
  const Mesh uniform = decimate(vase, 1200);
  const Mesh uneven = decimate_unevenly(vase, 1200, 700);
  EXPECT_LE(uneven.n_vertices(), 700u);
  EXPECT_GE(uneven.n_vertices(), 690u);
  const auto [low_before, high_before] = halves(uniform);
  const auto [low, high] = halves(uneven);
  // The locked half keeps its vertices (up to the box centre moving a little).
  EXPECT_GE(low, 95 * low_before / 100) << "dense half " << low_before << " -> " << low;
  EXPECT_LE(high, high_before / 3) << "coarse half " << high_before << " -> " << high;
  EXPECT_TRUE(compute_stats(uneven).manifold);
  EXPECT_THROW(decimate_unevenly(vase, 700, 1200), InputError);
}

TEST(BumpySphere, CarriesItsBumpsOnTheDetailedHalfOnly) {
  const Mesh sphere = bumpy_sphere(4, 40, 0.1f, 0.15f);
  float lowest_detailed = 1, highest_detailed = 0, farthest_plain = 0, nearest_plain = 1;
  for (auto v : sphere.tri().vertices()) {
    const Vec3 p = sphere.tri().point(v);
    const float r = p.norm();
    if (on_detailed_half(p)) {
      lowest_detailed = std::min(lowest_detailed, r), highest_detailed = std::max(highest_detailed, r);
    } else {
      farthest_plain = std::max(farthest_plain, r), nearest_plain = std::min(nearest_plain, r);
    }
  }
  EXPECT_NEAR(farthest_plain, 0.5f, 1e-5f);
  EXPECT_NEAR(nearest_plain, 0.5f, 1e-5f);
  EXPECT_NEAR(lowest_detailed, 0.5f, 1e-5f);     // between the bumps: the sphere
  EXPECT_GT(highest_detailed, 0.5f * 1.08f);      // on a bump: up to height x radius
  EXPECT_THROW(bumpy_sphere(9), ConfigError);
  EXPECT_THROW(bumpy_sphere(3, 40, 0.1f, 0.f), ConfigError);
}

TEST(AddedShare, CountsOnlyTheVerticesBeyondTheStartOnTheDetailedHalf) {
  const Mesh start = make_icosphere(2);
  EXPECT_EQ(added_share_on_detailed_half(start, start), 0.0);
  // The level-3 sphere adds its vertices symmetrically: about half on each side.
  const double share = added_share_on_detailed_half(start, make_icosphere(3));
  EXPECT_GT(share, 0.4);
  EXPECT_LT(share, 0.6);
  // The uneven protocol's coarse half starts at its box centre: a plane further out holds fewer.
  const double cap = added_share_on_detailed_half(start, make_icosphere(3), 0.25f);
  EXPECT_GT(cap, 0.05);
  EXPECT_LT(cap, share - 0.1);
  EXPECT_EQ(added_share_on_detailed_half(start, make_icosphere(3), 1.f), 0.0);
}

}  // namespace
}  // namespace r3m
