#include "r3m/stylize/ablation.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <memory>

#include "r3m/core/errors.h"
#include "r3m/eval/coarsen.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"
#include "r3m/stylize/session.h"

namespace r3m {

namespace {

constexpr struct {
  AblationVariant variant;
  const char* name;
} kVariantNames[] = {{AblationVariant::kInput, "input"},
                     {AblationVariant::kRemeshOff, "off"},
                     {AblationVariant::kRemeshOn, "on"},
                     {AblationVariant::kSubdivided, "subdiv"}};

// Stylizes `start` towards `detailed` for the config's iterations; returns the
// stylized mesh in `start`'s coordinates.
Mesh stylize_towards(const Mesh& start, const Mesh& detailed, StylizeConfig config) {
  config.prompts.clear();
  config.image_prompt.clear();
  config.target_mesh.clear();
  config.render_every = 0;
  Session session(start, config, std::make_unique<TargetMeshGuidance>(detailed));
  session.set_snapshot_fields(false);  // headless: no heatmap to show
  for (int64_t i = 0; i < config.iterations; ++i) session.step();
  return session.stylized_mesh();
}

// The row's stylized runs, one per seed, and their mean.
void run_seeds(const Mesh& start, const Mesh& detailed, const AblationOptions& options, AblationRow& row) {
  for (int run = 0; run < options.seeds; ++run) {
    const auto start_time = std::chrono::steady_clock::now();
    StylizeConfig config = options.config;
    config.remesh = row.variant == AblationVariant::kRemeshOn;
    config.seed += static_cast<std::uint64_t>(run);
    const Mesh result = stylize_towards(start, detailed, config);
    row.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    row.vertices_end = result.n_vertices();
    if (!options.save_dir.empty()) {
      const std::string suffix = options.seeds > 1 ? "_seed" + std::to_string(config.seed) : "";
      save_mesh(result, options.save_dir / (row.mesh + "_" + variant_name(row.variant) + suffix + ".ply"));
    }
    row.per_seed.push_back(compare_meshes(result, detailed, options.compare));
    row.metrics.chamfer += row.per_seed.back().chamfer / options.seeds;
    row.metrics.normal_consistency += row.per_seed.back().normal_consistency / options.seeds;
  }
  row.seconds /= options.seeds;
}

}  // namespace

std::string variant_name(AblationVariant variant) {
  for (const auto& v : kVariantNames) {
    if (v.variant == variant) return v.name;
  }
  return "?";
}

AblationVariant parse_variant(const std::string& name) {
  for (const auto& v : kVariantNames) {
    if (name == v.name) return v.variant;
  }
  throw ConfigError("unknown ablation variant '" + name + "'; use input, off, on or subdiv");
}

std::vector<AblationRow> run_ablation(const std::string& name, const Mesh& detailed, const AblationOptions& options,
                                      const AblationProgress& progress) {
  validate(options.config);
  if (options.seeds < 1 || options.seeds > 100) {
    throw ConfigError("ablation seeds must be in [1, 100], got " + std::to_string(options.seeds));
  }
  const Mesh coarse = decimate(detailed, options.coarse_vertices);
  std::vector<AblationRow> rows;
  for (const AblationVariant variant : options.variants) {
    AblationRow row;
    row.mesh = name;
    row.variant = variant;
    const Mesh start = variant == AblationVariant::kSubdivided ? subdivide_midpoint(coarse) : coarse;
    row.vertices_start = row.vertices_end = start.n_vertices();
    if (variant == AblationVariant::kInput) {
      if (!options.save_dir.empty()) save_mesh(start, options.save_dir / (name + "_input.ply"));
      row.metrics = compare_meshes(start, detailed, options.compare);
    } else {
      run_seeds(start, detailed, options, row);
    }
    rows.push_back(row);
    if (progress) progress(row);
  }
  return rows;
}

std::string ablation_table(const std::vector<AblationRow>& rows) {
  std::string out =
      "| mesh | variant | vertices | Chamfer (1e-5) | normal consistency | seconds |\n"
      "|------|---------|----------|----------------|--------------------|---------|\n";
  for (const AblationRow& r : rows) {
    std::string chamfer = fmt::format("{:.2f}", 1e5 * r.metrics.chamfer);
    std::string consistency = fmt::format("{:.4f}", r.metrics.normal_consistency);
    if (r.per_seed.size() > 1) {  // the mean, then the range over the seeds
      const auto [c_lo, c_hi] = std::minmax_element(r.per_seed.begin(), r.per_seed.end(),
                                                    [](const auto& a, const auto& b) { return a.chamfer < b.chamfer; });
      const auto [n_lo, n_hi] =
          std::minmax_element(r.per_seed.begin(), r.per_seed.end(),
                              [](const auto& a, const auto& b) { return a.normal_consistency < b.normal_consistency; });
      chamfer += fmt::format(" ({:.2f}-{:.2f})", 1e5 * c_lo->chamfer, 1e5 * c_hi->chamfer);
      consistency += fmt::format(" ({:.4f}-{:.4f})", n_lo->normal_consistency, n_hi->normal_consistency);
    }
    out += fmt::format("| {} | {} | {} -> {} | {} | {} | {:.0f} |\n", r.mesh, variant_name(r.variant), r.vertices_start,
                       r.vertices_end, chamfer, consistency, r.seconds);
  }
  return out;
}

}  // namespace r3m
