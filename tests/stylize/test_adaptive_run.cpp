// Remeshing that adapts, at the defaults: vertices go where detail develops,
// keep going there after a live change, and a detailed input stays as it is.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include "r3m/core/errors.h"
#include "r3m/eval/coarsen.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "r3m/stylize/config.h"
#include "r3m/stylize/session.h"
#include "../common/shared_data.h"
#include "small_run.h"

namespace r3m {
namespace {

using testing::kData;
using testing::small_run_config;

struct PassCounts {
  std::size_t splits = 0, collapses = 0, flips = 0;
};

// Steps `session` to `until` iterations, adding up what each pass did.
PassCounts step_to(Session& session, int64_t until) {
  PassCounts counts;
  while (session.snapshot()->iteration < until) {
    session.step();
    const auto snap = session.snapshot();
    if (snap->last_remesh_iteration == snap->iteration) {
      counts.splits += snap->last_remesh.splits.size();
      counts.collapses += snap->last_remesh.collapses.size();
      counts.flips += snap->last_remesh.flips.size();
    }
  }
  return counts;
}

TEST(AdaptiveRun, VerticesGoWhereTheDetailDevelops) {
  const Mesh start = make_icosphere(2);
  Session session(start, small_run_config(80), std::make_unique<TargetMeshGuidance>(bumpy_sphere(4, 12, 0.15f, 0.3f)));
  const PassCounts counts = step_to(session, 80);
  const Mesh result = session.stylized_mesh();
  EXPECT_GT(counts.splits, start.n_vertices() / 4);
  EXPECT_GE(added_share_on_detailed_half(start, result), 0.65)
      << start.n_vertices() << " -> " << result.n_vertices() << " vertices";
  EXPECT_TRUE(compute_stats(result).manifold);
}

TEST(AdaptiveRun, ALiveChangeToDetailIsFollowedByNewSplitsThere) {
  const Mesh start = make_icosphere(2);
  Session session(start, small_run_config(120), std::make_unique<TargetMeshGuidance>(make_icosphere(4)));
  step_to(session, 60);
  session.set_guidance(std::make_unique<TargetMeshGuidance>(bumpy_sphere(4, 12, 0.15f, 0.3f)));
  const PassCounts after = step_to(session, 120);
  // The budget filled on the plain target; collapses of settled vertices
  // make room, and the passes after the change split again (the share on
  // the bumps is the protocol's, docs/remeshing-ablation.md: this small run
  // reads about 0.5).
  EXPECT_GT(after.splits, 0u) << "the topology froze after the change";
  EXPECT_GT(after.collapses, 0u);
  EXPECT_GT(session.snapshot()->last_remesh_iteration, 60);
}

TEST(AdaptiveRun, ADetailedInputGuidedTowardsItselfGainsFewVertices) {
  const Mesh horse = decimate(load_mesh(kData + "/meshes/horse.obj").mesh, 2000);
  Session session(horse, small_run_config(40), std::make_unique<TargetMeshGuidance>(horse));
  step_to(session, 40);
  EXPECT_LE(session.snapshot()->ids.size(0), static_cast<int64_t>(horse.n_vertices() * 5 / 4));
}

TEST(PaperPreset, SplitsCollapsesAndFlipsAndStaysManifold) {
  StylizeConfig c = small_run_config(60);
  apply_preset(c, "paper");
  const Mesh start = decimate(load_mesh(kData + "/meshes/vase.obj").mesh, 400);
  Session session(start, c, std::make_unique<TargetMeshGuidance>(load_mesh(kData + "/meshes/vase.obj").mesh));
  const PassCounts counts = step_to(session, 60);
  EXPECT_GT(counts.splits, 0u);
  EXPECT_GT(counts.collapses, 0u);
  EXPECT_GT(counts.flips, 0u);
  EXPECT_TRUE(compute_stats(session.stylized_mesh()).manifold);
}

TEST(PaperPreset, UnknownNamesAreOneLineListingTheValidOnes) {
  StylizeConfig c;
  try {
    apply_preset(c, "papr");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("papr"), std::string::npos) << m;
    EXPECT_NE(m.find("adaptive, paper"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  apply_preset(c, "paper");
  EXPECT_EQ(c.remesh_options.sizing_rule, SizingRule::kPaper);
  EXPECT_EQ(c.density_weight, 150);
  apply_preset(c, "adaptive");
  EXPECT_EQ(c.remesh_options.sizing_rule, SizingRule::kTargetLength);
  EXPECT_EQ(c.density_weight, StylizeConfig{}.density_weight);
}

}  // namespace
}  // namespace r3m
