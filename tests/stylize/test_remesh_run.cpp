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
  return c;
}

// Ranks with ties averaged.
std::vector<double> ranks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return r;
}

// Spearman rank correlation.
double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size()), mean = (n - 1) / 2;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  return sab / std::sqrt(saa * sbb);
}

// How closely vertex spacing follows curvature on the stylized mesh:
// Spearman(l_p, kappa_p); the more negative, the denser the bent regions.
double spacing_curvature_correlation(const Snapshot& snap) {
  const Mesh stylized = from_tensors(snap.vertices, snap.faces, snap.ids);
  const SizingField sizing = compute_sizing(stylized, snap.vertices, stylized.n_vertices());
  const auto l = snap.mean_length.contiguous();
  std::vector<double> spacing(l.data_ptr<float>(), l.data_ptr<float>() + l.numel());
  std::vector<double> curvature(sizing.curvature.begin(), sizing.curvature.end());
  return spearman(spacing, curvature);
}

struct RunResult {
  double chamfer = 0;
  double correlation_start = 0, correlation_end = 0;
};

RunResult run_towards(const Mesh& start, const Mesh& target, StylizeConfig c) {
  Session session(start, c, std::make_unique<TargetMeshGuidance>(target));
  RunResult r;
  r.correlation_start = spacing_curvature_correlation(*session.snapshot());
  for (int64_t i = 0; i < c.iterations; ++i) session.step();
  r.correlation_end = spacing_curvature_correlation(*session.snapshot());
  CompareOptions compare;
  compare.samples = 20000;
  r.chamfer = compare_meshes(session.stylized_mesh(), target, compare).chamfer;
  return r;
}

// Issue 11 item 2: with the energy on, a target-guided run from a coarse
// input is not worse than without it (5 % in Chamfer), and its vertex
// spacing follows curvature more closely than at the start.
TEST(DensityEnergyInARun, HelpsSpacingWithoutCostingAccuracy) {
  const Mesh vase = load_mesh(kData + "/meshes/vase.obj").mesh;
  const Mesh coarse = decimate(vase, 300);
  StylizeConfig c = small_config(100);
  c.remesh = false;  // the energy alone moves vertices
  const RunResult with_energy = run_towards(coarse, vase, c);
  c.density_weight = 0;
  const RunResult without = run_towards(coarse, vase, c);
  EXPECT_LE(with_energy.chamfer, 1.05 * without.chamfer)
      << "Chamfer with E_a " << with_energy.chamfer << ", without " << without.chamfer;
  EXPECT_LT(with_energy.correlation_end, with_energy.correlation_start)
      << "Spearman(l, kappa) " << with_energy.correlation_start << " -> " << with_energy.correlation_end;
  EXPECT_LT(with_energy.correlation_end, without.correlation_end)
      << "without E_a the correlation ends at " << without.correlation_end;
}

// Issue 11 item 5: under CLIP guidance (the tiny random-weight model) a run
// adds vertices, and the splits fire where the stylized surface bends more
// than on average.
void expect_growth_where_it_bends(const Mesh& start, int64_t iterations) {
  const clip::Clip model =
      clip::Clip::load(kData + "/clip/tiny-clip.pt", kData + "/clip/bpe_simple_vocab_16e6.txt.gz");
  StylizeConfig c = small_config(iterations);
  c.learning_rate = 1e-2;
  Session session(start, c, ClipGuidance::from_text(model, "a candle made of colorful crochet"));
  double split_curvature = 0, mean_curvature = 0;
  std::size_t splits = 0, passes = 0;
  for (int64_t i = 1; i <= iterations; ++i) {
    const auto before = session.snapshot();
    session.step();
    if (i % c.remesh_every != 0) continue;
    const Mesh stylized = from_tensors(before->vertices, before->faces, before->ids);
    const SizingField sizing = compute_sizing(stylized, before->vertices, stylized.n_vertices());
    std::map<VertexId, float> kappa;
    for (std::size_t k = 0; k < sizing.ids.size(); ++k) kappa[sizing.ids[k]] = sizing.curvature[k];
    const auto& report = session.snapshot()->last_remesh;
    for (const SplitRecord& s : report.splits) {
      split_curvature += 0.5 * (kappa[s.parents[0]] + kappa[s.parents[1]]);
      ++splits;
    }
    for (float k : sizing.curvature) mean_curvature += k / static_cast<double>(sizing.curvature.size());
    ++passes;
  }
  const Mesh out = session.base_mesh();
  EXPECT_GT(out.n_vertices(), start.n_vertices());
  const MeshStats stats = compute_stats(out);
  EXPECT_TRUE(stats.manifold);
  EXPECT_EQ(stats.euler, 2);
  ASSERT_GT(splits, 0u);
  EXPECT_GT(split_curvature / static_cast<double>(splits), mean_curvature / static_cast<double>(passes))
      << "splits at mean curvature " << split_curvature / splits << ", mesh mean " << mean_curvature / passes;
}

TEST(RemeshingUnderClip, CubeGrowsWhereItBends) { expect_growth_where_it_bends(make_cube(), 30); }

// The sphere is uniformly curved until the style bends it (measured here:
// curvature spreads from 1.9-2.0 to 1.8-5.1 around iteration 50), so 60.
TEST(RemeshingUnderClip, IcosphereGrowsWhereItBends) { expect_growth_where_it_bends(make_icosphere(2), 60); }

}  // namespace
}  // namespace r3m
