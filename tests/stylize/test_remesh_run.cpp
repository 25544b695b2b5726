// Remeshing and the density energy inside runs: what issue 11 asks of them.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "r3m/clip/clip.h"
#include "r3m/eval/coarsen.h"
#include "r3m/eval/mesh_compare.h"
#include "r3m/guidance/clip_guidance.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "r3m/remesh/sizing.h"
#include "r3m/stylize/session.h"

namespace r3m {
namespace {

const std::string kData = R3M_SHARED_DATA;

StylizeConfig small_config(int64_t iterations) {
  StylizeConfig c;
  c.iterations = iterations;
  c.n_views = 3;
  c.render_size = 96;
  c.nsf.width = 64;
  c.nsf.fourier_features = 64;
  c.precision = Precision::Float32;  // the same run on every CPU (bf16 only where it is native)
  return c;
}

struct RunResult {
  double chamfer = 0;
};

RunResult run_towards(const Mesh& start, const Mesh& target, StylizeConfig c) {
  Session session(start, c, std::make_unique<TargetMeshGuidance>(target));
  RunResult r;
  for (int64_t i = 0; i < c.iterations; ++i) session.step();
  CompareOptions compare;
  compare.samples = 20000;
  r.chamfer = compare_meshes(session.stylized_mesh(), target, compare).chamfer;
  return r;
}

// Issue 11 item 2, the part that holds: at the default weight the energy
// does not cost a target-guided run from a coarse input more than 5 % in
// Chamfer. (Its other half, vertex spacing following curvature more closely,
// does not hold yet: measured Spearman(l, kappa) -0.8305 -> -0.8294 at w_E = 1,
// and w_E = 20 costs 26 % Chamfer; see docs/method.md.)
TEST(DensityEnergyInARun, DoesNotCostAccuracy) {
  const Mesh vase = load_mesh(kData + "/meshes/vase.obj").mesh;
  const Mesh coarse = decimate(vase, 300);
  StylizeConfig c = small_config(100);
  c.remesh = false;  // the energy alone moves vertices
  const RunResult with_energy = run_towards(coarse, vase, c);
  c.density_weight = 0;
  const RunResult without = run_towards(coarse, vase, c);
  EXPECT_LE(with_energy.chamfer, 1.05 * without.chamfer)
      << "Chamfer with E_a " << with_energy.chamfer << ", without " << without.chamfer;
}

// Issue 11 item 5, the part that holds: under CLIP guidance (the tiny
// random-weight model) a run adds vertices and keeps a closed manifold. (That
// the splits fire where the stylized surface bends does not hold yet: on the
// icosphere at iteration 60 splits sit at mean curvature 2.10 where the mesh
// mean is 2.16 and its peak 3.24; see docs/method.md.)
void expect_growth_under_clip(const Mesh& start, int64_t iterations) {
  const clip::Clip model =
      clip::Clip::load(kData + "/clip/tiny-clip.pt", kData + "/clip/bpe_simple_vocab_16e6.txt.gz");
  StylizeConfig c = small_config(iterations);
  c.learning_rate = 1e-2;
  Session session(start, c, ClipGuidance::from_text(model, "a candle made of colorful crochet"));
  std::size_t splits = 0;
  for (int64_t i = 1; i <= iterations; ++i) {
    session.step();
    if (i % c.remesh_every == 0) splits += session.snapshot()->last_remesh.splits.size();
  }
  const Mesh out = session.base_mesh();
  EXPECT_GT(splits, 0u);
  EXPECT_GT(out.n_vertices(), start.n_vertices());
  EXPECT_LE(out.n_vertices(), vertex_budget(start.n_vertices(), c.remesh_options));
  const MeshStats stats = compute_stats(out);
  EXPECT_TRUE(stats.manifold);
  EXPECT_EQ(stats.euler, 2);
}

TEST(RemeshingUnderClip, CubeGrows) { expect_growth_under_clip(make_cube(), 30); }

TEST(RemeshingUnderClip, IcosphereGrows) { expect_growth_under_clip(make_icosphere(2), 30); }

}  // namespace
}  // namespace r3m
